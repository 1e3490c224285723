//! Placeholder: the episodic Natural Actor-Critic learner arrives with issue 4.
