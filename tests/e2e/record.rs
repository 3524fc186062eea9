//! `pintwin run --record`: a recording of `scenarios/bent-pin.toml` decodes with rerun's own
//! decoder and holds each entity with the expected number of rows.

use crate::common::{pintwin, root};

#[test]
fn bent_pin_recording_decodes_with_the_expected_entities() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("bent-pin.rrd");
    let json = dir.path().join("bent-pin.json");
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
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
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
