//! Integration tests of pintwin-kinematics against the URDF, finite differences and itself.

mod asset;
mod fk_urdf;
mod ik;
mod jacobian;
mod support;
