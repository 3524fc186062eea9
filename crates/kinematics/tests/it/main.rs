use pintwin_kinematics::*;
#[test]
fn scratch() {
    let k = UrKinematics::ur10();
    let d = std::f64::consts::PI / 180.0;
    for (a, b) in [(-80.0, 90.0), (-75.0, 90.0), (-80.0, 95.0), (-75.0, 85.0), (-70.0, 80.0)] {
        let q = [0.0, a * d, b * d, (-90.0 - a - b) * d, -90.0 * d, 90.0 * d];
        let p = k.fk_tool(&q);
        println!("{a} {b}: {} rot {} manip {}", p.translation.vector.transpose(), p.rotation.angle(), k.manipulability(&q));
    }
}
