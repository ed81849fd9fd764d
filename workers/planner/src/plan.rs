//! Plans as text: Fast Downward's `sas_plan` format.
use crate::ground::GroundTask;

/// One `(action arg ...)` a line, then `; cost = N (general cost)` (or `(unit cost)`).
pub fn sas_plan(task: &GroundTask, plan: &[u32], cost: u64, unit_cost: bool) -> String {
    let mut s = String::new();
    for &o in plan {
        s.push_str(&task.operator_text(&task.operators[o as usize]));
        s.push('\n');
    }
    s.push_str(&format!(
        "; cost = {cost} ({})\n",
        if unit_cost {
            "unit cost"
        } else {
            "general cost"
        }
    ));
    s
}
