//! Prints the figures' spatula (`SpatulaGeometry::default()`) as the TOML lines of
//! `reproduce/scenes/spatula.toml` that carry its geometry: per segment (shaft, neck, pad) the
//! points and the start section (and the end section where it differs), then the two probe points (shaft end, pad tip); every
//! number at full precision (the scene test holds the scene to the library's run to 1e-9).
use cgcm::geometry::spatula::SpatulaGeometry;
use cgcm::rod::SectionShape;

fn main() {
    let g = SpatulaGeometry::default();
    let section = |s: &SectionShape| match s {
        SectionShape::Rectangle { width, thickness } => {
            format!("{{ shape = \"rectangle\", width = {width:?}, thickness = {thickness:?} }}")
        }
        other => panic!("the spatula's sections are rectangles, not {other:?}"),
    };
    for s in g.segments() {
        let pts: Vec<String> = s
            .points
            .iter()
            .map(|p| format!("[{:?}, {:?}]", p.x, p.y))
            .collect();
        println!("points = [{}]", pts.join(", "));
        println!("section.start = {}", section(&s.profile.start));
        if s.profile.end != s.profile.start {
            println!("section.end = {}", section(&s.profile.end));
        }
    }
    let segs = g.segments();
    let top = segs[0].points[0];
    let tip = *segs[2].points.last().expect("a pad point");
    println!("point = [{:?}, {:?}]", top.x, top.y);
    println!("point = [{:?}, {:?}]", tip.x, tip.y);
}
