//! The drilled board as contact geometry: each hole a ring of convex wedges (with the chamfer
//! cut into their top edge) filling a square cell around it, and cuboids for the plate between
//! the cells. All pieces go into one compound collider in the board frame (origin on the top
//! surface at the centre of the hole grid, Z up).

use std::f64::consts::PI;

use nalgebra::Vector2;
use pintwin_core::BoardSpec;
use rapier3d_f64::math::{Pose as RPose, Vector as RVector};
use rapier3d_f64::prelude::SharedShape;

/// Wedges per hole. The hole is a regular polygon whose faces sit slightly inside the true
/// circle so the polygon's radius deviates from the hole's by at most +-(1/cos(pi/N) - 1)/2 of
/// the clearance (+-0.86 um for the paper's 0.2 mm clearance at N = 24).
pub const HOLE_SEGMENTS: usize = 24;

/// The face distance of the hole polygon for a pin of radius `pin_radius_m` in a hole of
/// radius `hole_radius_m`: the pin centre's free region is then a polygon whose inradius and
/// circumradius straddle the true clearance.
pub(crate) fn polygon_face_radius_m(hole_radius_m: f64, pin_radius_m: f64) -> f64 {
    let clearance = hole_radius_m - pin_radius_m;
    let stretch = 1.0 / (PI / HOLE_SEGMENTS as f64).cos();
    pin_radius_m + clearance * 2.0 / (1.0 + stretch)
}

/// Half the side of the square cell around each hole that the wedges fill.
fn cell_half_m(board: &BoardSpec) -> f64 {
    let mut half = 2.0 * board.hole_diameter_m;
    if board.hole_columns > 1 {
        half = half.min(0.5 * board.pitch_x_m);
    }
    if board.hole_rows > 1 {
        half = half.min(0.5 * board.pitch_y_m);
    }
    half
}

/// Distance from a square's centre to its boundary along angle `a`.
fn ray_to_square(half: f64, a: f64) -> f64 {
    half / a.cos().abs().max(a.sin().abs())
}

/// The board's shapes in the board frame, for a compound collider. `face_radius_m` is the
/// distance of each hole's flat faces from its axis (see [`polygon_face_radius_m`]).
pub(crate) fn board_shapes(board: &BoardSpec, face_radius_m: f64) -> Vec<(RPose, SharedShape)> {
    let t = board.thickness_m;
    let c = board.chamfer_m;
    let half = cell_half_m(board);
    let vertex_r = face_radius_m / (PI / HOLE_SEGMENTS as f64).cos();
    let holes = board.hole_positions_in_board();
    let mut shapes = Vec::new();
    for h in &holes {
        for k in 0..HOLE_SEGMENTS {
            let a0 = 2.0 * PI * k as f64 / HOLE_SEGMENTS as f64;
            let a1 = 2.0 * PI * (k + 1) as f64 / HOLE_SEGMENTS as f64;
            let mut ring: Vec<(f64, f64)> = Vec::new();
            for a in [a0, a1] {
                ring.push((a, vertex_r));
                ring.push((a, ray_to_square(half, a)));
            }
            let mut pts: Vec<RVector> = Vec::new();
            for (a, r) in &ring {
                let (s, co) = a.sin_cos();
                let inner = (*r - vertex_r).abs() < 1e-15;
                let p = |rr: f64, z: f64| RVector::new(h.x + rr * co, h.y + rr * s, z);
                pts.push(p(*r, -t));
                if inner && c > 0.0 {
                    let scale = (vertex_r + c / (PI / HOLE_SEGMENTS as f64).cos()) / vertex_r;
                    pts.push(p(*r, -c));
                    pts.push(p(*r * scale, 0.0));
                } else {
                    pts.push(p(*r, 0.0));
                }
            }
            // The square's corners inside this wedge's angular span.
            for corner in 0..4 {
                let ac = PI / 4.0 + PI / 2.0 * corner as f64;
                if ac > a0 + 1e-12 && ac < a1 - 1e-12 {
                    let (s, co) = ac.sin_cos();
                    let r = half * 2f64.sqrt();
                    for z in [-t, 0.0] {
                        pts.push(RVector::new(h.x + r * co, h.y + r * s, z));
                    }
                }
            }
            if let Some(shape) = SharedShape::convex_hull(&pts) {
                shapes.push((RPose::IDENTITY, shape));
            }
        }
    }
    // The plate outside the cells: a grid of rectangles on the cells' edges, merged along X.
    let cells: Vec<Vector2<f64>> = holes;
    let mut xs = vec![-0.5 * board.size_m[0], 0.5 * board.size_m[0]];
    let mut ys = vec![-0.5 * board.size_m[1], 0.5 * board.size_m[1]];
    for h in &cells {
        xs.extend([h.x - half, h.x + half]);
        ys.extend([h.y - half, h.y + half]);
    }
    let dedup = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    };
    dedup(&mut xs);
    dedup(&mut ys);
    let in_cell = |x: f64, y: f64| {
        cells
            .iter()
            .any(|h| (x - h.x).abs() < half && (y - h.y).abs() < half)
    };
    for j in 0..ys.len() - 1 {
        let (y0, y1) = (ys[j], ys[j + 1]);
        let mut run: Option<f64> = None;
        for i in 0..xs.len() {
            let solid = i < xs.len() - 1 && !in_cell(0.5 * (xs[i] + xs[i + 1]), 0.5 * (y0 + y1));
            match (solid, run) {
                (true, None) => run = Some(xs[i]),
                (false, Some(x0)) => {
                    let x1 = xs[i];
                    let centre = RVector::new(0.5 * (x0 + x1), 0.5 * (y0 + y1), -0.5 * t);
                    shapes.push((
                        RPose::from_translation(centre),
                        SharedShape::cuboid(0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * t),
                    ));
                    run = None;
                }
                _ => {}
            }
        }
    }
    shapes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid_at(shapes: &[(RPose, SharedShape)], p: RVector) -> bool {
        shapes.iter().any(|(pose, s)| s.contains_point(pose, p))
    }

    #[test]
    fn holes_are_open_and_the_plate_is_solid() {
        let board = BoardSpec::paper_board();
        let r_face = polygon_face_radius_m(0.0005, 0.0003);
        let shapes = board_shapes(&board, r_face);
        let z = -0.0008;
        for h in board.hole_positions_in_board() {
            assert!(!solid_at(&shapes, RVector::new(h.x, h.y, z)));
            // Just inside the face radius: open; just outside the vertex radius: solid.
            for k in 0..48 {
                let a = 2.0 * PI * k as f64 / 48.0;
                let (s, c) = a.sin_cos();
                let inside = r_face - 1e-6;
                let outside = r_face / (PI / HOLE_SEGMENTS as f64).cos() + 1e-6;
                assert!(!solid_at(
                    &shapes,
                    RVector::new(h.x + inside * c, h.y + inside * s, z)
                ));
                assert!(solid_at(
                    &shapes,
                    RVector::new(h.x + outside * c, h.y + outside * s, z)
                ));
            }
        }
        // Between holes and near the plate's edge: solid. Beyond the edge or above: empty.
        assert!(solid_at(&shapes, RVector::new(0.0, 0.0, z)));
        assert!(solid_at(&shapes, RVector::new(0.0149, 0.0149, z)));
        assert!(solid_at(&shapes, RVector::new(-0.0149, 0.001, z)));
        assert!(!solid_at(&shapes, RVector::new(0.0151, 0.0, z)));
        assert!(!solid_at(&shapes, RVector::new(0.0, 0.0, 0.0001)));
    }

    #[test]
    fn chamfer_widens_the_mouth_only() {
        let mut board = BoardSpec::paper_board();
        board.chamfer_m = 0.0002;
        let r_face = polygon_face_radius_m(0.0005, 0.0003);
        let shapes = board_shapes(&board, r_face);
        let h = board.hole_positions_in_board()[0];
        let r = r_face + 0.0001;
        assert!(!solid_at(&shapes, RVector::new(h.x + r, h.y, -0.00001)));
        assert!(solid_at(&shapes, RVector::new(h.x + r, h.y, -0.0005)));
    }
}
