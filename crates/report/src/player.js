// The robot player of gaitlab's reports: the robot drawn on a canvas from a trajectory, with
// play, pause and a scrub bar; no network, no library. report/mod.rs writes the data of each
// animation and calls gaitlabPlayer(id, FRAMES, GEO, GROUND):
// FRAMES: [t, q (x, z, beta, phi1..6), contacts (0/1 x 6), x_dot, forces (fx x 6, fz x 6)];
// GEO: { body: [length, height], leg: length, hinges: [offset x 6] } (m); GROUND: [x, z] (m).
function gaitlabPlayer(id, FRAMES, GEO, GROUND) {
  const cv = document.getElementById(id), ctx = cv.getContext('2d');
  const scrub = document.getElementById(id + '-scrub'), play = document.getElementById(id + '-play'), out = document.getElementById(id + '-readout');
  scrub.max = FRAMES.length - 1;
  let i = 0, playing = true;
  const S = 900; // pixels per metre
  function draw() {
    const f = FRAMES[i], q = f[1], c = f[2];
    const cx = q[0], W = cv.width, H = cv.height;
    const X = (x) => W / 2 + (x - cx) * S, Z = (z) => H - 60 - z * S;
    ctx.clearRect(0, 0, W, H);
    ctx.strokeStyle = '#8b6b3d'; ctx.lineWidth = 2; ctx.beginPath();
    GROUND.forEach((g, k) => k ? ctx.lineTo(X(g[0]), Z(g[1])) : ctx.moveTo(X(g[0]), Z(g[1]))); ctx.stroke();
    const cb = Math.cos(q[2]), sb = Math.sin(q[2]);
    // legs: left (1, 3, 5) dark and thick, right (2, 4, 6) light; along (sin(beta-phi), -cos(beta-phi));
    // red dots: tips in contact, green: the ground force on them
    for (let leg = 0; leg < 6; leg++) {
      const p = GEO.hinges[leg], hx = q[0] + p * cb, hz = q[1] + p * sb, th = q[2] - q[3 + leg];
      const tx = hx + GEO.leg * Math.sin(th), tz = hz - GEO.leg * Math.cos(th);
      ctx.strokeStyle = leg % 2 === 0 ? '#1f4e79' : '#9ecae1'; ctx.lineWidth = leg % 2 === 0 ? 5 : 3;
      ctx.beginPath(); ctx.moveTo(X(hx), Z(hz)); ctx.lineTo(X(tx), Z(tz)); ctx.stroke();
      if (c[leg]) {
        ctx.fillStyle = '#d62728'; ctx.beginPath(); ctx.arc(X(tx), Z(tz), 4, 0, 2 * Math.PI); ctx.fill();
        // ground force on the tip, 1 px per 0.5 N
        const fx = f[4][leg], fz = f[4][6 + leg];
        ctx.strokeStyle = '#2ca02c'; ctx.lineWidth = 2; ctx.beginPath();
        ctx.moveTo(X(tx), Z(tz)); ctx.lineTo(X(tx) + 2 * fx, Z(tz) - 2 * fz); ctx.stroke();
      }
    }
    const l = GEO.body[0] / 2, h = GEO.body[1] / 2;
    ctx.fillStyle = 'rgba(80,80,80,0.85)'; ctx.beginPath();
    [[-l, -h], [l, -h], [l, h], [-l, h]].forEach((b, k) => {
      const x = q[0] + cb * b[0] - sb * b[1], z = q[1] + sb * b[0] + cb * b[1];
      k ? ctx.lineTo(X(x), Z(z)) : ctx.moveTo(X(x), Z(z));
    });
    ctx.closePath(); ctx.fill();
    out.textContent = 't = ' + f[0].toFixed(2) + ' s, x = ' + q[0].toFixed(3) + ' m, velocity ' + f[3].toFixed(3) + ' m/s';
    scrub.value = i;
  }
  function tick() { if (playing) { i = (i + 1) % FRAMES.length; draw(); } }
  play.onclick = () => { playing = !playing; play.textContent = playing ? 'pause' : 'play'; };
  scrub.oninput = () => { i = +scrub.value; draw(); };
  draw(); setInterval(tick, 20);
}
