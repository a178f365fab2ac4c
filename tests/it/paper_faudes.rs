//! The paper's plant (Sec. 5, derived for the Sec. 8 partition: 4 rings ×
//! 12 sectors, 96 states, every detection state initial) and a supervisor
//! of the shape of S_f (Sec. 6), solved by libFAUDES and by sctc. This runs
//! the several-initial-states path of both tools at the size of the real
//! example, with the project's event names (`O[i,j]`, `Cr_minus`, ...)
//! passing through `.gen` files.

use crate::oracle;
use sctc::des::{self, Relation};
use sctc::faudes::{gen_name_problems, write_gen};
use sctc::hybrid::derive_plant;

#[test]
fn paper_plant_and_inward_supervisor_agree_with_libfaudes() {
    let (design, certs) = crate::common::paper();
    let g = derive_plant(&design, &certs);
    assert!(
        g.initial().len() > 1,
        "the paper's plant starts in every detection state"
    );
    let h = crate::common::s_f(&design.partition, false);
    assert!(
        gen_name_problems(&g).is_empty(),
        "{:?}",
        gen_name_problems(&g)
    );

    let dir = oracle::scratch("paper_faudes");
    let (gp, hp) = (dir.join("G.gen"), dir.join("H.gen"));
    std::fs::write(&gp, write_gen(&g)).unwrap();
    std::fs::write(&hp, write_gen(&h)).unwrap();
    let (sup_p, par_p) = (dir.join("supcon.gen"), dir.join("parallel.gen"));
    let a = |p: &std::path::Path| oracle::arg(p);
    let answers = oracle::batch(
        &dir,
        &[
            vec!["info".into(), a(&gp)],
            vec!["supcon".into(), a(&gp), a(&hp), a(&sup_p)],
            vec!["parallel".into(), a(&gp), a(&hp), a(&par_p)],
            vec!["controllable".into(), a(&gp), a(&hp)],
            vec!["nonblocking".into(), a(&gp)],
        ],
    );
    let answers: Vec<serde_json::Value> = answers
        .into_iter()
        .map(|r| r.unwrap_or_else(|e| panic!("libFAUDES: {e}")))
        .collect();
    assert_eq!(answers[0]["states"], g.num_states());
    assert_eq!(answers[0]["transitions"], g.num_transitions());

    let ours_sup = des::supcon(&g, &h).expect("supcon").supervisor;
    let theirs_sup = oracle::read_gen(&sup_p);
    assert!(ours_sup.num_states() > 0);
    let rel = des::compare(&ours_sup, &theirs_sup);
    assert_eq!(
        (rel.generated, rel.marked),
        (Relation::Equal, Relation::Equal)
    );

    let ours_par = des::parallel(&g, &h);
    let theirs_par = oracle::read_gen(&par_p);
    assert_eq!(
        (ours_par.num_states(), ours_par.num_transitions()),
        (theirs_par.num_states(), theirs_par.num_transitions())
    );
    let rel = des::compare(&ours_par, &theirs_par);
    assert_eq!(
        (rel.generated, rel.marked),
        (Relation::Equal, Relation::Equal)
    );

    let ctrl = des::is_controllable(&g, &h)
        .expect("controllable")
        .controllable;
    assert_eq!(serde_json::Value::Bool(ctrl), answers[3]);
    assert_eq!(
        serde_json::Value::Bool(des::is_nonblocking(&g).nonblocking),
        answers[4]
    );

    let ours_path = dir.join("supcon.sctc.gen");
    std::fs::write(&ours_path, write_gen(&ours_sup)).unwrap();
    let eq = oracle::run(&["langeq", &a(&sup_p), &a(&ours_path)]);
    assert_eq!(eq["generated"], true);
    assert_eq!(eq["marked"], true);
}
