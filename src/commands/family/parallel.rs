//! The family's runs on every core.

use compliance_sim::study::family_file::{Family, FamilyRun};

/// `f` on every run, on as many threads as the machine has (each run is
/// deterministic, so the result does not depend on the thread count), in
/// the family's order.
pub(super) fn par_map<T: Send>(family: &Family, f: impl Fn(&FamilyRun) -> T + Sync) -> Vec<T> {
    let threads = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1)
        .min(family.runs.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut rows: Vec<(usize, T)> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(r) = family.runs.get(i) else { break };
                        mine.push((i, f(r)));
                    }
                    mine
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_default())
            .collect()
    });
    rows.sort_by_key(|(i, _)| *i);
    rows.into_iter().map(|(_, r)| r).collect()
}
