//! What is injected into the simulated device now: the scenario's scripted
//! faults ([`crate::world::fault_script`]) over the ones set by hand
//! ([`crate::Simulation::inject_sensor_fault`], `set_supply_scale`).
//!
//! Ground truth of the simulation: it drives the sensor channels, the supply
//! and the valves, and is shown as "injected"; the controller never reads it.

use crate::device::sensors::SensorFault;
use crate::world::fault_script::{FaultKind, ScriptedFault};

/// Which sensor of a leg a fault is injected into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensorKind {
    /// The rod potentiometer.
    Position,
    /// Head-chamber pressure.
    PressureHead,
    /// Rod-chamber pressure.
    PressureRod,
}

impl SensorKind {
    fn index(self) -> usize {
        match self {
            SensorKind::Position => 0,
            SensorKind::PressureHead => 1,
            SensorKind::PressureRod => 2,
        }
    }
}

/// The injected faults: by hand and scripted.
#[derive(Debug, Clone, PartialEq)]
pub struct Injections {
    manual: [[SensorFault; 3]; 6],
    manual_supply_scale: f64,
    scripted: Vec<ScriptedFault>,
}

impl Injections {
    /// None by hand, `scripted` from the scenario.
    pub fn new(scripted: Vec<ScriptedFault>) -> Self {
        Self {
            manual: [[SensorFault::None; 3]; 6],
            manual_supply_scale: 1.0,
            scripted,
        }
    }

    /// Sets a fault by hand (it stays until set back to [`SensorFault::None`]).
    pub fn set_manual(&mut self, leg: usize, kind: SensorKind, fault: SensorFault) {
        self.manual[leg.min(5)][kind.index()] = fault;
    }

    /// Sets the supply scale by hand (1 = nominal; non-finite is ignored).
    pub fn set_manual_supply_scale(&mut self, scale: f64) {
        self.manual_supply_scale = if scale.is_finite() {
            scale.clamp(0.0, 1.0)
        } else {
            1.0
        };
    }

    fn active(&self, t_s: f64) -> impl Iterator<Item = &ScriptedFault> {
        self.scripted.iter().filter(move |f| f.active_at(t_s))
    }

    /// The fault of one channel at `t_s`: a scripted one wins over one by hand.
    pub fn channel_fault(&self, t_s: f64, leg: usize, kind: SensorKind) -> SensorFault {
        let scripted =
            self.active(t_s)
                .filter(|f| f.leg == leg)
                .find_map(|f| match (f.kind, kind) {
                    (FaultKind::PositionDropout, SensorKind::Position)
                    | (
                        FaultKind::PressureDropout,
                        SensorKind::PressureHead | SensorKind::PressureRod,
                    ) => Some(SensorFault::Dropout),
                    (FaultKind::PositionStuck, SensorKind::Position)
                    | (FaultKind::PressureStuck, SensorKind::PressureHead) => {
                        Some(SensorFault::Stuck)
                    }
                    (FaultKind::PositionNoise, SensorKind::Position)
                    | (FaultKind::PressureNoise, SensorKind::PressureHead) => {
                        Some(SensorFault::Noisy(f.magnitude_si))
                    }
                    _ => None,
                });
        scripted.unwrap_or(self.manual[leg.min(5)][kind.index()])
    }

    /// Supply pressure as a fraction of nominal at `t_s`.
    pub fn supply_scale(&self, t_s: f64) -> f64 {
        self.active(t_s)
            .filter(|f| f.kind == FaultKind::SupplyDrop)
            .map(|f| f.magnitude_si)
            .fold(self.manual_supply_scale, f64::min)
    }

    /// The most leg `leg`'s valve delivers at `t_s` (V), at most `plant_limit_v`.
    pub fn valve_limit_v(&self, t_s: f64, leg: usize, plant_limit_v: f64) -> f64 {
        self.active(t_s)
            .filter(|f| f.kind == FaultKind::ValveSaturation && f.leg == leg)
            .map(|f| f.magnitude_si)
            .fold(plant_limit_v, f64::min)
    }

    /// What is injected at `t_s`, as `kind:leg` (legs 1..6), for display.
    pub fn codes(&self, t_s: f64) -> Vec<String> {
        let mut out: Vec<String> = self
            .active(t_s)
            .map(|f| match f.kind {
                FaultKind::SupplyDrop => f.kind.name().to_string(),
                k => format!("{}:{}", k.name(), f.leg + 1),
            })
            .collect();
        let names = ["position", "pressure_head", "pressure_rod"];
        for (leg, channels) in self.manual.iter().enumerate() {
            for (c, fault) in channels.iter().enumerate() {
                let what = match fault {
                    SensorFault::None => continue,
                    SensorFault::Dropout => "dropout",
                    SensorFault::Stuck => "stuck",
                    SensorFault::Noisy(_) => "noise",
                };
                out.push(format!("{}_{what}:{}", names[c], leg + 1));
            }
        }
        if self.manual_supply_scale < 1.0 {
            out.push("supply_drop".into());
        }
        out.dedup();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scripted_wins_while_active_and_codes_name_it() {
        let mut inj = Injections::new(vec![ScriptedFault {
            kind: FaultKind::PositionStuck,
            leg: 2,
            start_s: 1.0,
            end_s: Some(2.0),
            magnitude_si: 0.0,
        }]);
        inj.set_manual(2, SensorKind::Position, SensorFault::Noisy(1e-3));
        assert_eq!(
            inj.channel_fault(0.5, 2, SensorKind::Position),
            SensorFault::Noisy(1e-3)
        );
        assert_eq!(
            inj.channel_fault(1.5, 2, SensorKind::Position),
            SensorFault::Stuck
        );
        assert_eq!(
            inj.channel_fault(1.5, 1, SensorKind::Position),
            SensorFault::None
        );
        assert!(inj.codes(1.5).contains(&"position_stuck:3".to_string()));
        assert_eq!(inj.supply_scale(1.5), 1.0);
        inj.set_manual_supply_scale(0.5);
        assert_eq!(inj.supply_scale(1.5), 0.5);
    }
}
