//! The command line: errors name the file, the line and the valid names;
//! `list` shows every component; `check` prints the effective configuration.
use std::process::Command;

fn mpslab(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_mpslab"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

/// Guards the listing against the registry: every registered choice of
/// every variant and scene axis, and every parameter, is named by `list`.
#[test]
fn list_names_every_registered_choice_and_parameter() {
    use mpslab::choice::{walk, Choice};
    let (ok, out, _) = mpslab(&["list"]);
    assert!(ok);
    let roots = [
        &mpslab::config::VariantConfig::NODE,
        &mpslab::config::SceneConfig::NODE,
    ];
    for root in roots {
        for (key, node, k) in walk(root, "") {
            let c = node.choices[k];
            if node.repr == mpslab::choice::Repr::Table {
                assert!(
                    key.is_empty() || out.contains(&format!("[{key}]")),
                    "list lacks [{key}]"
                );
            } else {
                assert!(
                    out.contains(&format!("  {} ", c.name)),
                    "list lacks `{key}` choice `{}`",
                    c.name
                );
            }
            for p in c.params {
                assert!(
                    out.contains(&format!("{} = ", p.name)),
                    "list lacks `{}` of `{key}` choice `{}`",
                    p.name,
                    c.name
                );
            }
        }
    }
}

#[test]
fn check_prints_resolved_defaults_and_derived_values() {
    let (ok, out, err) = mpslab(&[
        "check",
        "scenes/dam_break.toml",
        "--variant",
        "variants/seed.toml",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("[pressure.source]\nkind = \"number_density\"\ngamma = 0.2"),
        "{out}"
    );
    let comp: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("compressibility = "))
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert_eq!(comp, 0.45e-9);
    assert!(out.contains("particles = { fluid = 800"), "{out}");
    assert!(
        out.contains("viscosity_scheme = \"crank_nicolson\""),
        "{out}"
    );
}

#[test]
fn a_typo_in_a_variant_is_refused_with_file_line_and_choices() {
    let dir = std::env::temp_dir().join(format!("mpslab-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("typo.toml");
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/variants/seed.toml"))
        .unwrap()
        .replace("kind = \"crank_nicolson\"", "kind = \"crank_nicholson\"");
    std::fs::write(&bad, text).unwrap();
    let (ok, _, err) = mpslab(&[
        "check",
        "scenes/dam_break.toml",
        "--variant",
        bad.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("typo.toml: line ")
            && err.contains("`crank_nicolson`")
            && err.contains("crank_nicholson"),
        "{err}"
    );
    let (ok, _, err) = mpslab(&[
        "check",
        "scenes/dam_break.toml",
        "--variant",
        "variants/seed.toml",
        "--set",
        "free_surface.beta=1.5",
    ]);
    assert!(!ok);
    assert!(
        err.contains("`free_surface.beta` must be in (0, 1), got 1.5"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
