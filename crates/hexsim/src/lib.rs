//! Placeholder: the sagittal-plane hexapod simulator arrives with issue 3.
