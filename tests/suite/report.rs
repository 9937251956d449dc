//! The report writers: atomic files, CSV and JSON that refuse non-finite numbers, SVG plots.

use gearwear::io::csv::{Cell, CsvTable};
use gearwear::io::{write_json_atomic, write_text_atomic};
use gearwear::plot::Plot;

#[test]
fn csv_refuses_non_finite_and_names_the_column() {
    let mut t = CsvTable::new(&["phase", "k_n_per_m"]);
    t.push_nums(&[0.0, 1.0e9]);
    t.push(vec![Cell::Num(0.5), Cell::Num(f64::NAN)]);
    let err = t.to_bytes().unwrap_err().to_string();
    assert!(err.contains("k_n_per_m"), "{err}");
}

#[test]
fn csv_round_trips_numbers_exactly() {
    let mut t = CsvTable::new(&["a", "b", "label"]);
    let v = 0.1 + 0.2;
    t.push(vec![
        Cell::Num(v),
        Cell::Int(-3),
        Cell::from("quasi-periodic"),
    ]);
    let text = String::from_utf8(t.to_bytes().unwrap()).unwrap();
    let line = text.lines().nth(1).unwrap();
    let first: f64 = line.split(',').next().unwrap().parse().unwrap();
    assert_eq!(first, v);
    assert!(line.ends_with("-3,quasi-periodic"));
}

#[test]
fn json_refuses_nan_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("x.json");
    let value = serde_json::json!({ "ok": 1.0, "cases": [{ "lyapunov": f64::NAN }] });
    let err = write_json_atomic(&path, &value).unwrap_err().to_string();
    assert!(err.contains("cases[0].lyapunov"), "{err}");
    assert!(!path.exists(), "nothing may be written when refused");
    write_json_atomic(&path, &serde_json::json!({ "ok": [1.0, 2.0] })).unwrap();
    assert!(std::fs::read_to_string(&path).unwrap().contains("\"ok\""));
}

#[test]
fn atomic_write_replaces_whole_file_and_leaves_no_temp() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.txt");
    write_text_atomic(&path, "first version, long text").unwrap();
    write_text_atomic(&path, "second").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "temporary files left behind");
}

#[test]
fn plot_renders_svg_with_labels_and_skips_non_finite() {
    let plot = |mid: Option<(f64, f64)>| {
        let mut line = vec![(0.0, 1.0), (1.0, 2.0)];
        line.extend(mid);
        let last = line.len() - 1;
        line.swap(1, last);
        Plot::new("Mesh stiffness", "mesh phase Y (-)", "k (N/m)")
            .line("total", line)
            .points("pairs", vec![(0.2, 1.5)], 2)
            .cells("regime", vec![(0.3, 1.2)], 0.1, 0.1)
    };
    let svg = plot(Some((0.5, f64::NAN))).to_svg().unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("Mesh stiffness"));
    assert!(svg.contains("k (N/m)"));
    // Skipped means drawn as if absent: the same SVG, byte for byte, as the plot without the
    // point (and as with an infinite one), and the axes span only the finite points. By hand:
    // x in [0, 1], y in [1, 2], each padded by 5 % of its span.
    let without = plot(None);
    assert_eq!(svg, without.to_svg().unwrap());
    assert_eq!(svg, plot(Some((f64::INFINITY, 1.7))).to_svg().unwrap());
    assert!(!svg.contains("NaN"));
    let ((x0, x1), (y0, y1)) = plot(Some((0.5, f64::NAN))).ranges();
    for (got, want) in [(x0, -0.05), (x1, 1.05), (y0, 0.95), (y1, 2.05)] {
        assert!((got - want).abs() < 1e-12, "{got} vs {want}");
    }
    // On a log axis the non-positive amplitude is skipped the same way (the point leaves the
    // x extent too): the same SVG as without it.
    let log = |pts: Vec<(f64, f64)>| {
        Plot::new("Spectrum", "frequency / w_h (-)", "amplitude (-)")
            .line("x", pts)
            .log_y()
            .to_svg()
            .unwrap()
    };
    let svg = log(vec![(0.0, 0.0), (1.0, 1e-3), (2.0, 1e-1)]);
    assert!(svg.contains("Spectrum"));
    assert_eq!(svg, log(vec![(1.0, 1e-3), (2.0, 1e-1)]));
}

#[test]
fn tick_labels_are_compact() {
    use gearwear::plot::tick_label;
    assert_eq!(tick_label(0.0), "0");
    assert_eq!(tick_label(0.25), "0.25");
    assert_eq!(tick_label(2.0), "2");
    assert_eq!(tick_label(1.5e6), "1.5e6");
    assert_eq!(tick_label(1e7), "1e7");
    assert_eq!(tick_label(-2e-4), "-2e-4");
}
