//! The sensor study's claims in docs/IDENTIFICATION.md: with the true model
//! and the feed-forward, 0.1 N and 3 % are met on seven of nine family
//! plants at 14 bits (stiction and combined miss) and on eight at 16
//! (combined misses), and more bits never make a plant's floor worse by
//! more than run-to-run scatter.

use compliance_sim::study::sensor_study::study;

#[test]
fn fourteen_and_sixteen_bits_meet_the_goal_where_the_docs_say() {
    let rows = study(&[14, 16]).expect("family");
    let meets = |k: usize| -> Vec<&str> {
        rows.iter()
            .filter(|(_, f)| f[k].valid && f[k].force_n[1] <= 0.1 && f[k].stiffness[1] <= 0.03)
            .map(|(n, _)| *n)
            .collect()
    };
    let misses = |k: usize| -> Vec<&str> {
        rows.iter()
            .map(|(n, _)| *n)
            .filter(|n| !meets(k).contains(n))
            .collect()
    };
    assert_eq!(misses(0), ["stiction", "combined"], "14 bits");
    assert_eq!(misses(1), ["combined"], "16 bits");
    for (name, f) in &rows {
        assert!(f.iter().all(|x| x.valid), "{name}");
        // 16 bits is no worse than 14 on the force (0.005 N of scatter).
        assert!(f[1].force_n[1] <= f[0].force_n[1] + 0.005, "{name}: {f:?}");
    }
}
