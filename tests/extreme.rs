//! Issue #5: every extreme case with its asserted bound. The cases, their
//! expectations and bounds live in `common/extreme_cases.rs`, shared with
//! `examples/stability.rs`, which tables them into STABILITY.md.

#[path = "common/rng.rs"]
mod rng;
#[path = "common/extreme_cases.rs"]
mod cases;

use std::sync::Mutex;

/// Heavy cases (GiB textures, 64 Mpixel targets) run one at a time.
static HEAVY: Mutex<()> = Mutex::new(());

fn check(name: &str) {
    let heavy = cases::cases().iter().any(|c| c.name == name && c.heavy);
    let _guard = heavy.then(|| HEAVY.lock().unwrap_or_else(|e| e.into_inner()));
    cases::run(name).assert_ok(name);
}

macro_rules! case_tests {
    ($($test:ident => $name:literal),+ $(,)?) => {
        $(#[test] fn $test() { check($name); })+
        /// Every case in the table has a test here.
        const TESTED: &[&str] = &[$($name),+];
    };
}

case_tests! {
    grazing_plane_at_89_99_degrees_samples_the_exact_texel => "grazing_plane_89_99_deg",
    triangles_crossing_the_near_plane_and_eye_render_their_visible_part => "near_plane_crossing_w_negative_and_near_zero",
    tiny_and_huge_w_render_like_w_of_one => "tiny_and_huge_w",
    slivers_cover_exactly_the_samples_inside_them => "sliver_triangles_area_1e-6",
    sub_pixel_triangles_cover_exactly_the_samples_inside_them => "sub_pixel_triangles",
    degenerate_triangles_draw_nothing => "degenerate_collinear_and_repeated_vertices",
    fans_and_strips_cover_every_interior_pixel_exactly_once => "watertight_fan_and_strip",
    coordinates_far_outside_the_viewport_do_not_overflow_and_cover_exactly => "coordinates_1e7_pixels_outside",
    texture_1x1_1xn_nx1_match_the_f64_reference => "tiny_textures_1x1_1xn_nx1",
    npot_textures_match_the_f64_reference => "npot_textures",
    uv_offsets_of_1e7_periods_render_like_offset_zero => "uv_offset_1e4_to_1e7_periods",
    uv_error_does_not_grow_with_coordinate_magnitude => "uv_error_vs_coordinate_magnitude",
    lod_far_below_zero_and_beyond_the_last_level_match_the_reference => "lod_far_below_zero_and_beyond_last_level",
    anisotropy_ratio_of_1e6_keeps_sigma2_and_matches_the_reference => "anisotropy_ratio_1e6",
    nan_inf_and_denormal_sampler_inputs_give_defined_finite_output => "nan_inf_denormal_sampler_inputs",
    denormal_vertices_render_like_normal_ones => "denormal_vertices",
    anti_aliasing_is_watertight_tiling_free_and_exact_at_the_extremes => "anti_aliasing_extremes",
    bump_1x1_and_1xn_height_maps_have_no_gradient_across_and_the_analytic_one_along => "bump_tiny_height_maps_1x1_1xn",
    bump_heights_0_and_1_render_the_plain_scene_times_the_flat_intensity => "bump_heights_0_and_1",
    bump_scale_0_is_flat_and_1e6_stays_within_ambient_and_base => "bump_scale_0_and_1e6",
    bump_grazing_light_stays_within_ambient_and_base => "bump_grazing_light",
    embm_dudv_at_the_ends_shifts_the_lookup_by_the_matrix_columns => "embm_dudv_at_minus_1_and_plus_1",
    embm_matrix_1e7_periods_away_meets_its_f32_bound => "embm_matrix_1e7_periods",
    bump_16_bit_maps_keep_their_precision => "bump_16_bit_maps",
    huge_8192_target_is_written_everywhere_with_exact_uv => "huge_target_8192x8192",
    texture_16384_square_renders_exact_texels_and_means => "texture_16384x16384",
}

#[test]
fn every_case_has_a_test() {
    let names: Vec<&str> = cases::cases().iter().map(|c| c.name).collect();
    for n in &names {
        assert!(TESTED.contains(n), "case {n} has no test");
    }
    assert_eq!(names.len(), TESTED.len());
}

#[test]
fn stability_md_lists_exactly_the_cases() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/STABILITY.md");
    let text = std::fs::read_to_string(path).expect("STABILITY.md exists (cargo run --release --example stability -- STABILITY.md)");
    let listed: Vec<String> = text
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .map(str::to_string)
        .collect();
    let mut listed_unique = listed.clone();
    listed_unique.dedup();
    let names: Vec<String> = cases::cases().iter().map(|c| c.name.to_string()).collect();
    assert_eq!(listed_unique, names, "STABILITY.md is stale: regenerate it with the stability example");
}
