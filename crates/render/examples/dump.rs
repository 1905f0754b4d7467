fn main() {
    for (name, t) in [("fig7", 0.0), ("fig7", 20.0), ("fig8", 30.0)] {
        let mut sim = compliance_sim::Simulation::new(compliance_sim::Scenario::load(name).unwrap());
        sim.run_until(t);
        let mut s = sim.snapshot();
        let vals = std::mem::take(&mut s.field.values);
        let trail = std::mem::take(&mut s.trail_world_m);
        println!("{name} t={t}: {:?}", s);
        println!("trail len {} first {:?} last {:?}", trail.len(), trail.first(), trail.last());
        let (mut mi, mut ma) = (f32::MAX, f32::MIN);
        for v in &vals { mi = mi.min(*v); ma = ma.max(*v); }
        println!("values {} min {mi} max {ma}", vals.len());
    }
}
