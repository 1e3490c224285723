//! Frames of the robot for `render_mode="rgb_array"`: the drawing of the reports' robot
//! player (crates/report/src/player.js) — the ground, the legs (left 1, 3, 5 dark and
//! thick, right 2, 4, 6 light), a red dot on each tip on the ground, the body box — as RGB
//! pixels, the camera following the body.

use hexsim::{BETA, Model, N_LEGS, SimState, Terrain, X, Z, phi};
use plotters::prelude::*;

/// The share of the frame's width that one metre takes: the frame shows about 1.1 m.
const METRES_ACROSS: f64 = 1.1;
/// A tip this close to the ground or below it counts as on it, for the dot (m).
const CONTACT_M: f64 = 1e-3;

/// The robot in `state` on `terrain`, `width` × `height` RGB pixels, row by row.
pub fn frame(
    model: &Model,
    terrain: &Terrain,
    state: &SimState,
    width: u32,
    height: u32,
) -> Result<Vec<u8>, String> {
    if !(16..=4096).contains(&width) || !(16..=4096).contains(&height) {
        return Err(format!(
            "frame size {width} x {height}: expected 16..=4096 pixels each way"
        ));
    }
    let mut buffer = vec![0u8; (width * height * 3) as usize];
    draw(model, terrain, state, width, height, &mut buffer).map_err(|e| e.to_string())?;
    Ok(buffer)
}

fn draw(
    model: &Model,
    terrain: &Terrain,
    state: &SimState,
    width: u32,
    height: u32,
    buffer: &mut [u8],
) -> Result<(), Box<dyn std::error::Error>> {
    let area = BitMapBackend::with_buffer(buffer, (width, height)).into_drawing_area();
    area.fill(&WHITE)?;
    let q = &state.q;
    let scale = f64::from(width) / METRES_ACROSS;
    let ground_px = f64::from(height) * 0.8;
    let px = |x: f64, z: f64| {
        (
            (f64::from(width) / 2.0 + (x - q[X]) * scale).round() as i32,
            (ground_px - z * scale).round() as i32,
        )
    };
    let half = METRES_ACROSS / 2.0 + 0.05;
    let ground: Vec<(i32, i32)> = (0..=200)
        .map(|i| q[X] - half + 2.0 * half * f64::from(i) / 200.0)
        .map(|x| px(x, terrain.height(x)))
        .collect();
    area.draw(&PathElement::new(
        ground,
        RGBColor(0x8b, 0x6b, 0x3d).stroke_width(2),
    ))?;
    let p = model.params();
    let (cb, sb) = (q[BETA].cos(), q[BETA].sin());
    for leg in 0..N_LEGS {
        let offset = p.legs.hinge_offsets_m[leg];
        let (hx, hz) = (q[X] + offset * cb, q[Z] + offset * sb);
        let theta = q[BETA] - q[phi(leg)];
        let (tx, tz) = (
            hx + p.legs.length_m * theta.sin(),
            hz - p.legs.length_m * theta.cos(),
        );
        let style = if leg % 2 == 0 {
            RGBColor(0x1f, 0x4e, 0x79).stroke_width(5)
        } else {
            RGBColor(0x9e, 0xca, 0xe1).stroke_width(3)
        };
        area.draw(&PathElement::new(vec![px(hx, hz), px(tx, tz)], style))?;
        if tz <= terrain.height(tx) + CONTACT_M {
            area.draw(&Circle::new(
                px(tx, tz),
                4,
                RGBColor(0xd6, 0x27, 0x28).filled(),
            ))?;
        }
    }
    let (l, h) = (p.body.length_m / 2.0, p.body.height_m / 2.0);
    let body: Vec<(i32, i32)> = [(-l, -h), (l, -h), (l, h), (-l, h)]
        .iter()
        .map(|&(bx, bz)| px(q[X] + cb * bx - sb * bz, q[Z] + sb * bx + cb * bz))
        .collect();
    area.draw(&Polygon::new(body, RGBColor(80, 80, 80).filled()))?;
    area.present()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_shows_the_body_and_the_ground() {
        let model = Model::new(hexsim::ModelParams::default()).unwrap();
        let state = SimState::at_rest(0.15);
        let (w, h) = (200, 120);
        let f = frame(&model, &Terrain::flat(), &state, w, h).unwrap();
        assert_eq!(f.len(), (w * h * 3) as usize);
        let pixel = |x: u32, y: u32| {
            let i = ((y * w + x) * 3) as usize;
            (f[i], f[i + 1], f[i + 2])
        };
        // the body's centre at 0.15 m above the ground line (80% down), grey
        let body_y = (0.8 * f64::from(h) - 0.15 * f64::from(w) / METRES_ACROSS).round() as u32;
        assert_eq!(pixel(w / 2, body_y), (80, 80, 80));
        // the ground line brown, the sky white
        let ground_y = (0.8 * f64::from(h)).round() as u32;
        assert_eq!(pixel(5, ground_y), (0x8b, 0x6b, 0x3d));
        assert_eq!(pixel(5, 5), (255, 255, 255));
        assert!(frame(&model, &Terrain::flat(), &state, 8, 8).is_err());
    }
}
