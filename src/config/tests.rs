use super::*;

const VARIANT: &str = r#"
name = "t"
kernel = "quadratic"

[free_surface]
kind = "number_density"
beta = 0.97

[viscosity]
kind = "crank_nicolson"

[pressure]
solver = { kind = "iccg", rel_tol = 1e-8 }
"#;

#[test]
fn a_complete_variant_parses_with_defaults() {
    let v = parse_variant(VARIANT, "v.toml", &[]).unwrap();
    assert_eq!(v.radii.laplacian, 3.1);
    assert_eq!(
        v.pressure.source,
        crate::pressure::SourceTerm::NumberDensity(crate::pressure::source::NumberDensity {
            gamma: 0.2
        })
    );
    assert_eq!(v.pressure.compressibility, 0.45e-9);
    assert!(v.pressure.clamp_negative);
}

/// Guards the typo message: file, line, and the list of valid names.
#[test]
fn unknown_viscosity_name_lists_the_valid_ones_with_line() {
    let text = VARIANT.replace("\"crank_nicolson\"", "\"crank_nicholson\"");
    let e = parse_variant(&text, "variants/typo.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("variants/typo.toml: line "), "{e}");
    assert!(e.contains("crank_nicholson"), "{e}");
    for name in ["none", "explicit", "crank_nicolson"] {
        assert!(e.contains(&format!("`{name}`")), "{e}");
    }
}

#[test]
fn unknown_kernel_and_solver_and_field_are_rejected() {
    let e = parse_variant(
        &VARIANT.replace("\"quadratic\"", "\"cubic\""),
        "v.toml",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("line 3") && e.contains("`standard`") && e.contains("`wendland`"),
        "{e}"
    );
    let e = parse_variant(&VARIANT.replace("\"iccg\"", "\"gmres\""), "v.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("gmres") && e.contains("`cholesky`"), "{e}");
    let e = parse_variant(
        &VARIANT.replace("beta = 0.97", "beta = 0.97\nbetta = 1"),
        "v.toml",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("betta"), "{e}");
}

/// Guards range checks: the message names the file, the field, the range and the value.
#[test]
fn beta_out_of_range_names_field_range_and_line() {
    let e = parse_variant(&VARIANT.replace("beta = 0.97", "beta = 1.5"), "v.toml", &[])
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "v.toml, line 7: `free_surface.beta` must be in (0, 1), got 1.5"
    );
}

#[test]
fn radius_below_l0_is_rejected() {
    let text = VARIANT.replace(
        "[free_surface]",
        "[radii]\nlaplacian = 0.8\n\n[free_surface]",
    );
    let e = parse_variant(&text, "v.toml", &[]).unwrap_err().to_string();
    assert!(e.contains("`radii.laplacian` must be in [1, 8]"), "{e}");
}

#[test]
fn set_overrides_apply_before_validation() {
    let o = Override::parse("free_surface.beta=0.9").unwrap();
    let v = parse_variant(VARIANT, "v.toml", &[o]).unwrap();
    assert_eq!(
        v.free_surface,
        variant::FreeSurfaceConfig::NumberDensity(crate::free_surface::NumberDensity { beta: 0.9 })
    );
    let o = Override::parse("variant.pressure.solver={kind=\"cholesky\"}").unwrap();
    let v = parse_variant(VARIANT, "v.toml", &[o]).unwrap();
    assert_eq!(v.pressure.solver.name(), "cholesky");
    // Changing only the kind leaves iccg's rel_tol behind, which cholesky refuses.
    let o = Override::parse("variant.pressure.solver.kind=cholesky").unwrap();
    let e = parse_variant(VARIANT, "v.toml", &[o])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown field `rel_tol`") && !e.contains("line"),
        "{e}"
    );
    let bad = Override::parse("free_surface.beta=2").unwrap();
    let e = parse_variant(VARIANT, "v.toml", &[bad])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--set free_surface.beta=2") && e.contains("must be in (0, 1)"),
        "{e}"
    );
    let e = parse_variant(VARIANT, "v.toml", &[Override::parse("nosuch=1").unwrap()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown key `nosuch`"), "{e}");
}

const SCENE: &str = r#"
name = "tank"
l0 = 0.05
end_time = 0.1

[time_step]
kind = "fixed"
dt = 1e-3

[effects]
gravity = {}

[geometry]
kind = "blocks"
domain = { min = [-0.2, -0.2], max = [1.2, 1.0] }
fluid = [ { min = [0.0, 0.0], max = [1.0, 0.5] } ]
wall = [ { min = [-0.2, -0.2], max = [1.2, 0.0] } ]
"#;

#[test]
fn a_block_scene_parses() {
    let s = parse_scene(SCENE, "s.toml", &[]).unwrap();
    assert_eq!(s.effects.names(), vec!["gravity"]);
    assert_eq!(s.fluid.density, 1000.0);
}

/// Guards the effect list: an unknown effect name is refused with the valid ones.
#[test]
fn unknown_effect_is_rejected_with_valid_names() {
    let e = parse_scene(
        &SCENE.replace("gravity = {}", "gravity = {}\nsurface_tension = {}"),
        "s.toml",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("surface_tension") && e.contains("`collision`") && e.contains("`outflow`"),
        "{e}"
    );
}

#[test]
fn nonpositive_dt_and_empty_fluid_are_rejected() {
    let e = parse_scene(&SCENE.replace("dt = 1e-3", "dt = 0.0"), "s.toml", &[])
        .unwrap_err()
        .to_string();
    assert_eq!(e, "s.toml, line 8: `time_step.dt` must be > 0, got 0");
    let e = parse_scene(
        &SCENE.replace(
            "fluid = [ { min = [0.0, 0.0], max = [1.0, 0.5] } ]",
            "fluid = []",
        ),
        "s.toml",
        &[],
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("`geometry.fluid` is empty"), "{e}");
}

#[test]
fn line_col_and_locate() {
    let t = "a = 1\n[x]\nb = 2\n[y.z]\nc = { d = 3 }\n";
    assert_eq!(line_col(t, 6), (2, 1));
    assert_eq!(locate(t, "x.b"), Some(3));
    assert_eq!(locate(t, "y.z.c.d"), Some(5));
    assert_eq!(locate(t, "q"), None);
}

/// Guards the section named in a typo inside a tagged table: the span
/// starts at the `[geometry]` header, and the message must name that table,
/// not the one before it.
#[test]
fn lattice_typo_names_the_geometry_table_and_the_valid_lattices() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/hydrostatic.toml"
    ))
    .unwrap()
    .replace(
        "kind = \"blocks\"",
        "kind = \"blocks\"\nlattice = \"hexgonal\"",
    );
    let e = parse_scene(&text, "scenes/typo.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("scenes/typo.toml: line "), "{e}");
    assert!(e.contains("in [geometry]"), "{e}");
    assert!(e.contains("`square` or `hexagonal`"), "{e}");
}

/// Guards the reports' gradient column: each form's name is the one a
/// variant file writes.
#[test]
fn gradient_form_names_match_the_variant_file_spelling() {
    use crate::config::variant::GradientForm;
    for form in GradientForm::ALL {
        assert_eq!(
            serde_json::to_string(&form).unwrap(),
            format!("\"{}\"", form.name())
        );
    }
}
