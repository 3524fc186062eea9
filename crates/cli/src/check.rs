//! `pintwin check FILE`: validate a scenario and print what it resolved.

use std::path::Path;
use std::process::ExitCode;

use pintwin_episode::Scenario;

/// Loads `file`, prints the resolved scenario, and returns success; errors carry the file and key.
pub(crate) fn run(file: &Path) -> anyhow::Result<ExitCode> {
    let s = Scenario::load(file)?;
    let clearance_m = s.component.clearance_m(&s.board);
    let t = s.world_from_board_perceived.translation.vector;
    println!("scenario   {} ({})", s.name, s.path.display());
    if !s.description.is_empty() {
        println!("           {}", s.description);
    }
    println!("seed       {}", s.seed);
    println!(
        "component  {}: {} x {} pins, {:.2} mm dia, {:.2} x {:.2} mm pitch ({})",
        s.component.name,
        s.component.pin_columns,
        s.component.pin_rows,
        s.component.pin_diameter_m * 1e3,
        s.component.pitch_x_m * 1e3,
        s.component.pitch_y_m * 1e3,
        s.component_path.display()
    );
    println!(
        "board      {}: {:.2} mm holes, {:.2} mm thick, radial clearance {:.3} mm ({})",
        s.board.name,
        s.board.hole_diameter_m * 1e3,
        s.board.thickness_m * 1e3,
        clearance_m * 1e3,
        s.board_path.display()
    );
    println!(
        "perceived  board at ({:.4}, {:.4}, {:.4}) m, insertion depth {:.2} mm",
        t.x,
        t.y,
        t.z,
        s.insertion_depth_m * 1e3
    );
    println!(
        "world      perception error {:?} m + N(0, {:?} m), defects {:?}, {} listed bent pin(s)",
        s.world.perception_error_m,
        s.world.perception_sigma_m,
        s.world.defects,
        s.world.bent_pins.len()
    );
    println!("sites      {}", s.sites().len());
    println!("params     {}", serde_json::to_string(&s.params)?);
    println!("twin       {}", serde_json::to_string(&s.twin)?);
    println!("safety     {}", serde_json::to_string(&s.safety)?);
    Ok(ExitCode::SUCCESS)
}
