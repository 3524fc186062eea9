//! Episode loop tests on an ideal arm whose contact follows the exact geometric oracle (the
//! twin's physics is tested in `pintwin-sim` and end to end in the workspace `tests/`).

mod geometric_arm;
mod loop_tests;
