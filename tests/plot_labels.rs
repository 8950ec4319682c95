//! Labels on pictures (examples/common/labels.rs): the report's plot labels
//! never overlap, and the filter sheet's names are drawn into the image.

#[path = "../examples/common/labels.rs"]
mod labels;

use labels::{LabelBox, draw_labels, place_labels};
use texrast::Image;

fn overlap(a: LabelBox, b: LabelBox) -> bool {
    a.0 < b.0 + b.2 && b.0 < a.0 + a.2 && a.1 < b.1 + b.3 && b.1 < a.1 + a.3
}

#[test]
fn placed_labels_never_overlap_each_other_or_the_points() {
    // The committed grazing-plane plot's crowd: mip_bilinear (0.59 ms, 23.6)
    // and trilinear_lockheed (0.68 ms, 21.0) sit a few pixels apart, with
    // trilinear and trilinear_sharp beside them.
    let points = [(400, 300), (412, 306), (418, 309), (409, 296), (600, 100), (404, 303)];
    let names = ["mip_bilinear", "trilinear_lockheed", "trilinear", "trilinear_sharp", "ewa", "mip_linear"];
    let sizes: Vec<(i32, i32)> = names.iter().map(|n| (7 * n.len() as i32, 13)).collect();
    let boxes = place_labels(&points, &sizes, 4);
    assert_eq!(boxes.len(), points.len());
    for (i, &a) in boxes.iter().enumerate() {
        assert_eq!((a.2, a.3), sizes[i], "a label keeps its size");
        for &b in &boxes[i + 1..] {
            assert!(!overlap(a, b), "labels {a:?} and {b:?} overlap");
        }
        for &(x, y) in &points {
            assert!(!overlap(a, (x - 4, y - 4, 8, 8)), "label {a:?} covers the point ({x}, {y})");
        }
    }
    // A lone label sits right beside its point.
    let lone = place_labels(&[(100, 100)], &[(40, 13)], 4)[0];
    assert!((lone.0 - 100).abs() < 12 && (lone.1 - 100).abs() < 30, "{lone:?}");
}

#[test]
fn drawn_labels_put_dark_text_on_a_white_box_and_leave_the_rest() {
    let img = Image::filled(200, 80, [40, 90, 160, 255]);
    let out = draw_labels(&img, &[(10, 10, "trilinear".into())], 20).unwrap();
    let (mut dark, mut white) = (0, 0);
    for y in 10..40 {
        for x in 10..120 {
            match out.pixel(x, y) {
                [r, g, b, 255] if r < 80 && g < 80 && b < 80 => dark += 1,
                [255, 255, 255, 255] => white += 1,
                _ => {}
            }
        }
    }
    assert!(dark > 50, "text pixels: {dark}");
    assert!(white > 200, "label box pixels: {white}");
    assert_eq!(out.pixel(190, 70), [40, 90, 160, 255], "outside the label unchanged");
}
