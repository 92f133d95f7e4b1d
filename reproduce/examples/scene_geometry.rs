//! Prints the figures' spatula (`SpatulaGeometry::default()`) as the `[[segments]]` and
//! `[[probes]]` tables of `reproduce/scenes/spatula.toml`: per part (shaft, neck, pad and the pad's
//! rounded end if it has one) its points, elements, order, material and sections, then the probes
//! `top` (shaft end) and `tip` (the pad's last point); every number at full precision (the scene
//! test holds the scene to fig3's run to 1e-9).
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
    let segs = g.segments();
    let names = ["shaft", "neck", "pad", "end"];
    for (s, name) in segs.iter().zip(names) {
        let pts: Vec<String> = s
            .points
            .iter()
            .map(|p| format!("[{:?}, {:?}]", p.x, p.y))
            .collect();
        let m = &s.material;
        println!("[[segments]]\nname = \"{name}\"");
        println!("points = [{}]", pts.join(", "));
        println!("elements = {}\norder = {}", s.elements, s.order);
        println!(
            "material = {{ youngs_modulus = {:e}, poisson_ratio = {:?}, density = {:?} }}",
            m.youngs_modulus, m.poisson_ratio, m.density
        );
        println!("section.start = {}", section(&s.profile.start));
        if s.profile.end != s.profile.start {
            println!("section.end = {}", section(&s.profile.end));
        }
        println!();
    }
    let top = segs[0].points[0];
    let tip = *segs.last().unwrap().points.last().expect("a pad point");
    println!(
        "[[probes]]\nname = \"top\"\npoint = [{:?}, {:?}]\n",
        top.x, top.y
    );
    println!(
        "[[probes]]\nname = \"tip\"\npoint = [{:?}, {:?}]",
        tip.x, tip.y
    );
}
