//! `pintwin run --record`: a recording of `scenarios/bent-pin.toml` decodes with rerun's own
//! decoder, holds each entity with the expected number of rows, and draws the one true scene
//! (the board where it truly was, the defective pins bent).

use std::path::Path;

use crate::common::{pintwin, root};

/// Runs `scenarios/bent-pin.toml` with a recording and a JSON report into `dir`.
fn record_bent_pin(dir: &Path) -> (std::path::PathBuf, serde_json::Value) {
    let rrd = dir.join("bent-pin.rrd");
    let json = dir.join("bent-pin.json");
    let file = root().join("scenarios/bent-pin.toml");
    let out = pintwin(&[
        "run",
        file.to_str().unwrap(),
        "--record",
        rrd.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (rrd, report)
}

/// Pin colours of the scene (`crates/viz/src/scene.rs`): bent red, straight brass.
const BENT_RGBA: [u8; 4] = [230, 40, 40, 255];
const STRAIGHT_RGBA: [u8; 4] = [210, 180, 90, 255];

#[test]
fn the_recording_draws_the_true_board_pose_and_exactly_the_bent_pins() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, report) = record_bent_pin(dir.path());
    let truth = &report["truth"];
    let offset: Vec<f64> = truth["board_offset_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // The scenario perceives the board with an error and has a bent pin: otherwise the true
    // and the perceived scene would look alike and this test could not tell them apart.
    let offset_norm = offset.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(offset_norm > 5e-5, "true board offset {offset:?} m");
    let mut bent = std::collections::BTreeMap::new();
    for b in truth["bent_pins"].as_array().unwrap() {
        let o = b["tip_offset_m"].as_array().unwrap();
        bent.insert(
            b["pin"].as_u64().unwrap() as usize,
            [o[0].as_f64().unwrap(), o[1].as_f64().unwrap()],
        );
    }
    assert!(!bent.is_empty(), "{truth}");
    // The report's truth is the scenario file's: its listed bent pins, its perceived board.
    let scenario =
        pintwin_episode::Scenario::load(&root().join("scenarios/bent-pin.toml")).unwrap();
    let listed: std::collections::BTreeMap<usize, [f64; 2]> = scenario
        .world
        .bent_pins
        .iter()
        .map(|b| (b.pin, b.tip_offset_m))
        .collect();
    assert_eq!(bent, listed);

    // One scene: the board drawn once, at its true pose; the perceived board beside it, off by
    // exactly the true offset (f32 positions near 1 m resolve about 1e-7 m).
    let poses = pintwin_viz::decode::translations(&rrd).unwrap();
    let board = &poses["world/board"];
    let perceived = &poses["world/board_perceived"];
    assert_eq!(board.len(), 1, "board transforms: {board:?}");
    assert_eq!(
        perceived.len(),
        1,
        "perceived board transforms: {perceived:?}"
    );
    for axis in 0..3 {
        let drawn = f64::from(board[0][axis]) - f64::from(perceived[0][axis]);
        assert!(
            (drawn - offset[axis]).abs() < 2e-6,
            "axis {axis}: board drawn {drawn} m from the perceived one, truth {} m",
            offset[axis]
        );
    }
    // The perceived board is where the scenario file says it was seen.
    let seen = scenario.world_from_board_perceived.translation.vector;
    for axis in 0..3 {
        assert!(
            (f64::from(perceived[0][axis]) - seen[axis]).abs() < 2e-6,
            "drawn {perceived:?}, seen at {seen:?}"
        );
    }

    // The socket's pins, drawn once: each a root-to-tip strip, the tip displaced by the pin's
    // true tip offset; exactly the bent ones red.
    let strips = pintwin_viz::decode::line_strips(&rrd).unwrap();
    let pins = &strips["world/socket/pins"];
    assert_eq!(pins.len(), 1, "pin drawings: {}", pins.len());
    let row = &pins[0];
    let pin_count = scenario.component.pin_count();
    assert_eq!(row.strips.len(), pin_count);
    assert_eq!(row.colors.len(), pin_count);
    let mut drawn_bent = Vec::new();
    for (i, (strip, color)) in row.strips.iter().zip(&row.colors).enumerate() {
        let (root, tip) = (strip[0], strip[strip.len() - 1]);
        let d = [
            f64::from(tip[0]) - f64::from(root[0]),
            f64::from(tip[1]) - f64::from(root[1]),
        ];
        let expected = bent.get(&i).copied().unwrap_or([0.0, 0.0]);
        assert!(
            (d[0] - expected[0]).abs() < 1e-7 && (d[1] - expected[1]).abs() < 1e-7,
            "pin {i}: tip drawn {d:?} m from its root, truth {expected:?} m"
        );
        if *color == BENT_RGBA {
            drawn_bent.push(i);
        } else {
            assert_eq!(*color, STRAIGHT_RGBA, "pin {i}");
        }
    }
    assert_eq!(drawn_bent, bent.keys().copied().collect::<Vec<_>>());
}

#[test]
fn bent_pin_recording_decodes_with_the_expected_entities() {
    let dir = tempfile::tempdir().unwrap();
    let (rrd, report) = record_bent_pin(dir.path());
    let attempts = report["attempts"].as_u64().unwrap() as usize;
    let duration_s = report["duration_s"].as_f64().unwrap();
    let counts = pintwin_viz::decode::entity_counts(&rrd).unwrap();
    let get = |k: &str| {
        *counts
            .get(k)
            .unwrap_or_else(|| panic!("no entity {k}: {counts:?}"))
    };

    // One force sample per driver tick (125 Hz), plus one static style row.
    let ticks = (duration_s * 125.0).round() as usize;
    let force = get("plots/wrench/force");
    assert!(
        force >= ticks && force <= ticks + 3,
        "{force} force rows for {ticks} ticks"
    );
    assert!(get("plots/wrench/threshold") >= ticks, "threshold rows");
    // One insertion goal point per attempt, one attempt log line per attempt.
    for n in 1..=attempts {
        assert_eq!(
            get(&format!("world/goals/attempt_{n}/insertion")),
            1,
            "attempt {n}"
        );
        assert!(
            counts.contains_key(&format!("pim/proposals/attempt_{n}")),
            "attempt {n}"
        );
    }
    assert_eq!(get("logs/attempts"), attempts);
    assert_eq!(get("plots/attempts/peak_force_n"), attempts);
    // The scene: board, socket with its pins, the true feasible region.
    for k in [
        "world/board/holes",
        "world/socket/pins",
        "pim/truth",
        "pim/feasible/region",
    ] {
        assert!(get(k) >= 1, "{k}");
    }
    assert!(get("world/socket") >= ticks / 2, "socket transforms");
    let size = std::fs::metadata(&rrd).unwrap().len();
    eprintln!("bent-pin recording: {size} bytes, {ticks} ticks, {attempts} attempts");
}
