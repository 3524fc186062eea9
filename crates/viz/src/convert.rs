//! Conversions from the project's f64 nalgebra types to the f32 arrays rerun takes.

use nalgebra::{UnitQuaternion, Vector3};

/// A vector as `[f32; 3]`.
pub(crate) fn f32x3(v: &Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// A rotation as rerun's quaternion (x, y, z, w).
pub(crate) fn quat_xyzw(q: &UnitQuaternion<f64>) -> rerun::Quaternion {
    let c = q.coords;
    rerun::Quaternion::from_xyzw([c.x as f32, c.y as f32, c.z as f32, c.w as f32])
}

/// Replaces characters that would split or escape an entity path part by `_`.
pub(crate) fn path_part(name: &str) -> String {
    let part: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if part.is_empty() {
        "_".to_owned()
    } else {
        part
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quaternion_is_x_y_z_w() {
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
        let r = quat_xyzw(&q);
        let [x, y, z, w] = r.0;
        assert!(x.abs() < 1e-7 && y.abs() < 1e-7 && (z.abs() - 1.0).abs() < 1e-7 && w.abs() < 1e-7);
    }

    #[test]
    fn path_parts_are_plain() {
        assert_eq!(path_part("insertion depth/mm"), "insertion_depth_mm");
        assert_eq!(path_part("sia.f_max_n"), "sia_f_max_n");
        assert_eq!(path_part(""), "_");
    }
}
