//! The paper's Tables 4-10 through the twin, within the reproduction's tolerances (3 %, 10 % for Table 9).

use ema_twin::analysis::reproduce::{JAM_TOLERANCE_PCT, TOLERANCE_PCT, reproduce};

#[test]
fn every_published_cell_is_reproduced() {
    let r = reproduce(|_, _| {});
    assert_eq!(r.cells.len(), 47, "Tables 4-10 hold 47 cells");
    for c in &r.cells {
        let tol = if c.table == 9 { JAM_TOLERANCE_PCT } else { TOLERANCE_PCT };
        assert!(
            c.error_pct.abs() <= tol,
            "table {} case {}: paper {} twin {:.3} ({:+.2} %)",
            c.table,
            c.case,
            c.paper,
            c.twin,
            c.error_pct
        );
    }
    assert!(r.table9_order && r.pass);
    // Table 10: the gust-loaded healthy actuator draws more than the degrading one.
    let t10: Vec<_> = r.cells.iter().filter(|c| c.table == 10).collect();
    assert!(t10[0].twin > t10[1].twin);
}
