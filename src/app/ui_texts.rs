//! For tests: the texts a frame of egui shapes shows, and where.

/// Every text the frame's shapes show.
pub fn texts(shapes: &[egui::epaint::ClippedShape]) -> Vec<String> {
    text_positions(shapes).into_iter().map(|(t, _)| t).collect()
}

/// Every text the frame's shapes show, with where it is drawn (its
/// galley's rect, clipped: what of it the window shows).
pub fn text_positions(shapes: &[egui::epaint::ClippedShape]) -> Vec<(String, egui::Rect)> {
    fn walk(s: &egui::Shape, clip: egui::Rect, out: &mut Vec<(String, egui::Rect)>) {
        match s {
            egui::Shape::Text(t) => out.push((
                t.galley.text().to_string(),
                t.visual_bounding_rect().intersect(clip),
            )),
            egui::Shape::Vec(v) => v.iter().for_each(|s| walk(s, clip, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for c in shapes {
        walk(&c.shape, c.clip_rect, &mut out);
    }
    out
}

/// The unclipped rect of every text: [`text_positions`] gives the clipped one.
pub fn unclipped(shapes: &[egui::epaint::ClippedShape]) -> Vec<(String, egui::Rect, egui::Rect)> {
    fn walk(s: &egui::Shape, clip: egui::Rect, out: &mut Vec<(String, egui::Rect, egui::Rect)>) {
        match s {
            egui::Shape::Text(t) => {
                out.push((t.galley.text().to_string(), t.visual_bounding_rect(), clip))
            }
            egui::Shape::Vec(v) => v.iter().for_each(|s| walk(s, clip, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for c in shapes {
        walk(&c.shape, c.clip_rect, &mut out);
    }
    out
}
