//! Which panels the window has room for and how big they are: the setup
//! panel (left), the readouts (right) and the plots (bottom) around the 3D
//! view, which keeps at least [`VIEW_MIN_PT`]. Panels the window cannot hold
//! collapse (the readouts stay longest); the toolbar's toggles open them
//! again, one side at a time where only one fits. Sizes the user dragged
//! (and restored ones) are wishes, clamped against the window every frame,
//! so that shrinking the window and growing it back returns them.

/// Smallest 3D view (points) the panels leave.
pub const VIEW_MIN_PT: [f32; 2] = [300.0, 150.0];
/// Narrowest setup and readouts panels (points): their widest rows fit.
pub const SETUP_MIN_PT: f32 = 270.0;
/// See [`SETUP_MIN_PT`].
pub const READOUTS_MIN_PT: f32 = 270.0;
/// Lowest plots panel (points).
pub const PLOTS_MIN_PT: f32 = 90.0;
/// Height of the toolbar and the timeline bar together (points, one row each).
const BARS_PT: f32 = 64.0;

/// What the user asked for: panels open, and their sizes (points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wish {
    /// Setup panel open.
    pub setup: bool,
    /// Readouts panel open.
    pub readouts: bool,
    /// Plots open.
    pub plots: bool,
    /// The side opened last wins where only one fits.
    pub setup_last: bool,
    /// Setup width, readouts width, plots height; `None`: the defaults.
    pub sizes_pt: Option<[f32; 3]>,
}

impl Default for Wish {
    fn default() -> Self {
        Self {
            setup: true,
            readouts: true,
            plots: true,
            setup_last: false,
            sizes_pt: None,
        }
    }
}

/// What this frame shows: each panel's size (points), `None` when collapsed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// Setup panel width.
    pub setup: Option<f32>,
    /// Readouts panel width.
    pub readouts: Option<f32>,
    /// Plots height.
    pub plots: Option<f32>,
    /// Largest width the setup panel may be dragged to.
    pub setup_max: f32,
    /// Largest width the readouts panel may be dragged to.
    pub readouts_max: f32,
    /// Largest plots height.
    pub plots_max: f32,
}

/// Lays out `wish` in a window `screen` points big.
pub fn fit(screen: egui::Vec2, wish: &Wish) -> Fit {
    let defaults = [
        (screen.x * 0.225).clamp(SETUP_MIN_PT, 340.0),
        (screen.x * 0.205).clamp(READOUTS_MIN_PT, 320.0),
        (screen.y * 0.28).clamp(110.0, 260.0),
    ];
    let want = wish.sizes_pt.unwrap_or(defaults);
    let want = |k: usize, lo: f32| {
        if want[k].is_finite() {
            want[k].max(lo)
        } else {
            defaults[k]
        }
    };
    let room_x = screen.x - VIEW_MIN_PT[0];
    let mut setup = wish.setup.then(|| want(0, SETUP_MIN_PT));
    let mut readouts = wish.readouts.then(|| want(1, READOUTS_MIN_PT));
    // Too wide for both: first shrink them towards their minimums, then
    // drop one (the one opened earlier), then the other.
    let total = |s: Option<f32>, r: Option<f32>| s.unwrap_or(0.0) + r.unwrap_or(0.0);
    if total(setup, readouts) > room_x {
        let extra = total(setup, readouts) - room_x;
        let slack_s = setup.map_or(0.0, |w| w - SETUP_MIN_PT);
        let slack_r = readouts.map_or(0.0, |w| w - READOUTS_MIN_PT);
        let slack = slack_s + slack_r;
        if slack >= extra && slack > 0.0 {
            let f = extra / slack;
            setup = setup.map(|w| w - slack_s * f);
            readouts = readouts.map(|w| w - slack_r * f);
        } else {
            setup = setup.map(|_| SETUP_MIN_PT);
            readouts = readouts.map(|_| READOUTS_MIN_PT);
            if setup.is_some() && readouts.is_some() {
                if wish.setup_last {
                    readouts = None;
                } else {
                    setup = None;
                }
            }
            if total(setup, readouts) > room_x {
                setup = None;
                readouts = None;
            }
        }
    }
    let side_room = |other: Option<f32>, lo: f32| (room_x - other.unwrap_or(0.0)).max(lo);
    let room_y = screen.y - BARS_PT - VIEW_MIN_PT[1];
    let plots_max = (screen.y * 0.45).min(room_y).max(PLOTS_MIN_PT);
    let plots =
        (wish.plots && room_y >= PLOTS_MIN_PT).then(|| want(2, PLOTS_MIN_PT).min(plots_max));
    Fit {
        setup_max: side_room(readouts, SETUP_MIN_PT),
        readouts_max: side_room(setup, READOUTS_MIN_PT),
        setup,
        readouts,
        plots,
        plots_max,
    }
}

/// The three panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PanelKind {
    /// Left.
    Setup,
    /// Right.
    Readouts,
    /// Bottom.
    Plots,
}

/// The layout's state across frames: the wish, this frame's fit, and the
/// size each panel was last drawn at (to tell a user's drag from a resize).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Layout {
    /// What the user asked for.
    pub wish: Wish,
    /// This frame's fit (set by the panels before anything is drawn).
    pub fit: Option<Fit>,
    drawn: [Option<f32>; 3],
}

impl Layout {
    /// `panel` set up to show at `size`: forced to it where the fit changed
    /// (window resized, panel toggled, sizes restored), else resizable within `range`.
    pub fn panel(
        &self,
        kind: PanelKind,
        size: f32,
        panel: egui::Panel,
        range: std::ops::RangeInclusive<f32>,
    ) -> egui::Panel {
        let panel = panel.resizable(true);
        if self.forced(kind, size) {
            panel.exact_size(size)
        } else {
            panel.size_range(range)
        }
    }

    fn forced(&self, kind: PanelKind, size: f32) -> bool {
        self.drawn[kind as usize].is_none_or(|d| (d - size).abs() > 0.5)
    }

    /// Notes that `kind`, asked for at `size`, was drawn at `drawn`: a
    /// different size on a frame that did not force it, with a mouse button
    /// held (`dragging`), is the user's drag, which becomes the wish (a
    /// panel that grew to fit its content is not).
    pub fn drawn(&mut self, kind: PanelKind, size: f32, drawn: f32, fit: &Fit, dragging: bool) {
        let k = kind as usize;
        if dragging && !self.forced(kind, size) && (drawn - size).abs() > 0.5 {
            let mut sizes = self.wish.sizes_pt.unwrap_or([
                fit.setup.unwrap_or(SETUP_MIN_PT),
                fit.readouts.unwrap_or(READOUTS_MIN_PT),
                fit.plots.unwrap_or(PLOTS_MIN_PT),
            ]);
            sizes[k] = drawn;
            self.wish.sizes_pt = Some(sizes);
        }
        self.drawn[k] = Some(drawn);
    }

    /// Opens or closes a panel (the toolbar's toggles). Opening a side makes
    /// it the one kept where only one fits.
    pub fn toggle(&mut self, kind: PanelKind) {
        let shown = self.fit.is_some_and(|f| match kind {
            PanelKind::Setup => f.setup.is_some(),
            PanelKind::Readouts => f.readouts.is_some(),
            PanelKind::Plots => f.plots.is_some(),
        });
        let w = &mut self.wish;
        match kind {
            PanelKind::Setup => {
                w.setup = !shown;
                w.setup_last |= !shown;
            }
            PanelKind::Readouts => {
                w.readouts = !shown;
                w.setup_last &= shown;
            }
            PanelKind::Plots => w.plots = !shown,
        }
        self.drawn[kind as usize] = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn view_left(screen: egui::Vec2, f: &Fit) -> egui::Vec2 {
        egui::vec2(
            screen.x - f.setup.unwrap_or(0.0) - f.readouts.unwrap_or(0.0),
            screen.y - BARS_PT - f.plots.unwrap_or(0.0),
        )
    }

    #[test]
    fn the_view_keeps_its_room_and_panels_collapse_in_order() {
        let wish = Wish::default();
        for (w, h, setup, readouts) in [
            (640.0, 400.0, false, true),
            (800.0, 500.0, false, true),
            (1280.0, 720.0, true, true),
            (1920.0, 1080.0, true, true),
        ] {
            let screen = egui::vec2(w, h);
            let f = fit(screen, &wish);
            assert_eq!(
                (f.setup.is_some(), f.readouts.is_some()),
                (setup, readouts),
                "{w}x{h}: {f:?}"
            );
            let v = view_left(screen, &f);
            assert!(
                v.x >= VIEW_MIN_PT[0] - 0.01 && v.y >= VIEW_MIN_PT[1] - 0.01,
                "{w}x{h}: view {v:?}"
            );
            assert!(f.plots.is_some(), "{w}x{h}");
        }
        // Opening setup on a small window closes the readouts instead.
        let f = fit(
            egui::vec2(640.0, 400.0),
            &Wish {
                setup_last: true,
                ..wish
            },
        );
        assert!(f.setup.is_some() && f.readouts.is_none());
    }

    #[test]
    fn sizes_come_back_after_a_shrink_and_are_clamped_on_restore() {
        let wish = Wish {
            sizes_pt: Some([330.0, 300.0, 200.0]),
            ..Wish::default()
        };
        let big = fit(egui::vec2(1600.0, 900.0), &wish);
        assert_eq!(
            (big.setup, big.readouts, big.plots),
            (Some(330.0), Some(300.0), Some(200.0))
        );
        let small = fit(egui::vec2(800.0, 500.0), &wish);
        assert!(
            small.setup.is_none() && small.readouts == Some(READOUTS_MIN_PT),
            "{small:?}"
        );
        // The wish is untouched by the shrink: growing back restores it.
        assert_eq!(fit(egui::vec2(1600.0, 900.0), &wish), big);
        // A saved size larger than the window (another monitor) is clamped.
        let huge = Wish {
            sizes_pt: Some([3000.0, 3000.0, 3000.0]),
            ..Wish::default()
        };
        let f = fit(egui::vec2(1280.0, 720.0), &huge);
        let v = view_left(egui::vec2(1280.0, 720.0), &f);
        assert!(
            v.x >= VIEW_MIN_PT[0] - 0.01 && v.y >= VIEW_MIN_PT[1] - 0.01,
            "{f:?}"
        );
    }
}
