//! Packing files: exact round trip and validation errors that name the grain.

use glam::DVec2;
use polydem::sample::*;

use super::params;

fn packing() -> Packing {
    let t = tessellate(&params(true, false, 11)).unwrap();
    let mut p = Packing::new(t.domain, 1e-3, 2500.0, 11, &t.cells);
    p.grains[3].velocity = Some(DVec2::new(0.1, -0.2));
    p.grains[3].angular_velocity = Some(3.5);
    p.grains[3].angle = Some(1.25);
    p.grains[4].wall = Some("bottom".into());
    p
}

#[test]
fn packing_file_round_trip() {
    let p = packing();
    let path = crate::common::scratch("sample.json");
    p.write(&path).unwrap();
    let q = Packing::read(&path).unwrap();
    std::fs::remove_file(&path).ok();
    // Bit for bit: serde_json's own float parser (without `float_roundtrip`) is 1 ulp off
    // for many 17-digit coordinates and fails this.
    assert_eq!(p, q);
    assert_eq!(q.polygons(), tessellate(&params(true, false, 11)).unwrap().cells);
}

fn read_err(text: &str) -> String {
    let e = Packing::from_json_str(text).unwrap_err();
    println!("{e}");
    e.to_string()
}

#[test]
fn packing_file_rejects_corruption_naming_the_grain() {
    let mut p = packing();
    p.grains[7].id = 7007;
    let text = p.to_json_string().unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let line = lines.iter().position(|l| l.contains("\"id\":7007,")).unwrap();
    let with_grain = |g: String| {
        let mut l = lines.clone();
        l[line] = &g;
        l.join("\n")
    };
    let grain = |vertices: &str| format!("    {{\"id\":7007,\"vertices\":{vertices},\"wall\":null}},");
    // Non-convex (a dart), clockwise, NaN as serde_json writes it (null) and as Python does.
    let e = read_err(&with_grain(grain("[[0,0],[2,0],[0.5,0.5],[0,2]]")));
    assert!(e.contains("grain id 7007 (index 7)") && e.contains("not convex at vertex 2"), "{e}");
    let e = read_err(&with_grain(grain("[[0,0],[0,1],[1,0]]")));
    assert!(e.contains("grain id 7007 (index 7)") && e.contains("not positive"), "{e}");
    let e = read_err(&with_grain(grain("[[0,0],[1,0],[null,1]]")));
    assert!(e.contains("grain id 7007 (index 7)") && e.contains("vertices[2][0]"), "{e}");
    let e = read_err(&with_grain(grain("[[0,0],[1,0],[0,NaN]]")));
    assert!(e.contains("grain id 7007 (index 7)") && e.contains("vertices[2][1]"), "{e}");
    let e = read_err(&with_grain(grain("[[0,0],[1,0],[0,-Infinity]]")));
    assert!(e.contains("grain id 7007 (index 7)") && e.contains("non-finite"), "{e}");
    let e = read_err(&with_grain(grain("[[0,0],[1,0]]")));
    assert!(e.contains("grain id 7007 (index 7)") && e.contains("3"), "{e}");
    let e = read_err(&with_grain("    {\"id\":8,\"vertices\":[[0,0],[1,0],[0,1]]},".into()));
    assert!(e.contains("grain id 8 (index 8) repeats the id of index 7"), "{e}");
    let e = read_err(&with_grain("    {\"vertices\":[[0,0],[1,0],[0,1]]},".into()));
    assert!(e.contains("index 7") && e.contains("missing field `id`"), "{e}");
    // Header: wrong version or format is reported before anything else.
    let e = read_err(&text.replace("\"version\": 1,", "\"version\": 2,"));
    assert!(e.contains("version 2 is not supported"), "{e}");
    let e = read_err(&text.replace("polydem-packing", "other"));
    assert!(e.contains("\"other\""), "{e}");
    let e = read_err(&text.replace("\"density\": 2500.0", "\"density\": -1.0"));
    assert!(e.contains("density = -1"), "{e}");
    // Writing refuses what reading would reject.
    p.grains[2].vertices[1].x = f64::NAN;
    let e = p.to_json_string().unwrap_err().to_string();
    assert!(e.contains("grain id 2 (index 2)") && e.contains("vertices"), "{e}");
}
