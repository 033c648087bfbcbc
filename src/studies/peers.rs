//! The same case for a peer code: MPS-Basic (Koshizuka–Shibata laboratory,
//! MIT licence, <https://github.com/MPS-Basic/MPS-Basic>), so that both codes
//! run one particle set with one physics, setting by setting, and the peer
//! benchmark (`benches/peers/peers.py`) can time them side by side.
//!
//! [`write_mps_basic_case`] writes MPS-Basic's `input.csv` (its particle file:
//! type 1 fluid, 2 wall, 3 dummy wall) and `settings.yml` from a built scene
//! and a variant, and returns every setting the two codes cannot share.
//! Variants that MPS-Basic cannot express (another kernel, source, gradient,
//! detector or viscosity scheme) are refused with the field named.

use crate::config::scene::SceneConfig;
use crate::config::VariantConfig;
use crate::effects::Stabilisation;
use crate::free_surface::FreeSurfaceConfig;
use crate::kernel::KernelChoice;
use crate::particles::Kind;
use crate::pressure::{GradientForm, LaplacianModel, SourceTerm};
use crate::scene::Scene;
use crate::shifting::ShiftingChoice;
use crate::viscosity::ViscosityConfig;
use std::fmt::Write as _;
use std::path::Path;

/// A setting that differs between the two codes, and why it cannot match.
#[derive(Clone, Debug, PartialEq)]
pub struct Mismatch {
    pub setting: &'static str,
    pub mpslab: String,
    pub peer: String,
}

/// Why a variant or scene cannot be written for MPS-Basic.
#[derive(Debug, thiserror::Error)]
pub enum PeerError {
    #[error("{field}: MPS-Basic has no equivalent of {what}")]
    Unsupported { field: &'static str, what: String },
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

fn unsupported(field: &'static str, what: impl std::fmt::Debug) -> PeerError {
    PeerError::Unsupported {
        field,
        what: format!("{what:?}"),
    }
}

/// The case as MPS-Basic reads it.
pub struct PeerCase {
    pub settings_yml: String,
    pub particles_csv: String,
    pub mismatches: Vec<Mismatch>,
}

/// Build MPS-Basic's particle file and settings for `scene` run with
/// `variant` at a fixed `dt` up to `end_time`.
pub fn mps_basic_case(
    scene: &Scene,
    variant: &VariantConfig,
    dt: f64,
    end_time: f64,
) -> Result<PeerCase, PeerError> {
    let cfg: &SceneConfig = &scene.config;
    if !matches!(variant.kernel, KernelChoice::Standard) {
        return Err(unsupported("kernel", variant.kernel));
    }
    let beta = match &variant.free_surface {
        FreeSurfaceConfig::NumberDensity(nd) => nd.beta,
        other => return Err(unsupported("free_surface.kind", other)),
    };
    let p = &variant.pressure;
    let gamma = match &p.source {
        SourceTerm::NumberDensity(s) => s.gamma,
        other => return Err(unsupported("pressure.source", other)),
    };
    if !matches!(p.gradient, GradientForm::Minimum) {
        return Err(unsupported("pressure.gradient", p.gradient));
    }
    if p.gradient_correction.enabled {
        return Err(unsupported("pressure.gradient_correction", "enabled"));
    }
    if !matches!(p.laplacian, LaplacianModel::Standard) {
        return Err(unsupported("pressure.laplacian", p.laplacian));
    }
    if !p.clamp_negative {
        return Err(unsupported(
            "pressure.clamp_negative",
            "false (MPS-Basic always clamps)",
        ));
    }
    if !matches!(variant.stabilisation, Stabilisation::Collision(_)) {
        return Err(unsupported("stabilisation", &variant.stabilisation));
    }
    if !matches!(variant.shifting, ShiftingChoice::None(_)) {
        return Err(unsupported("shifting", &variant.shifting));
    }
    let viscous = cfg.effects.viscosity.is_some();
    let nu = match (&variant.viscosity, viscous) {
        (_, false) => 0.0,
        (ViscosityConfig::Explicit(_), true) => cfg.fluid.viscosity,
        (ViscosityConfig::None(_), true) => 0.0,
        (other, true) => return Err(unsupported("viscosity.kind", other)),
    };
    let g = cfg
        .effects
        .gravity
        .as_ref()
        .map(|g| g.g)
        .unwrap_or([0.0, 0.0]);
    let (coll_d, coll_e) = match &cfg.effects.collision {
        Some(c) => (c.distance, c.restitution),
        // MPS-Basic always runs its collision; a distance of 0 never acts.
        None => (0.0, 0.0),
    };
    let r = &variant.radii;
    let l0 = cfg.l0;
    let space = &scene.space;
    // A margin beyond our box: MPS-Basic turns a particle that leaves its
    // domain into a ghost, where ours removes it at an open edge.
    let (lo, hi) = (
        [space.min[0] - 2.0 * l0, space.min[1] - 2.0 * l0],
        [space.max[0] + 2.0 * l0, space.max[1] + 2.0 * l0],
    );
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `mpslab peer-case` from scene `{}` and variant `{}`.",
        cfg.name, variant.name
    );
    let _ = writeln!(
        s,
        "dim: 2\nparticleDistance: {l0:e}\ndt: {dt:e}\nendTime: {end_time:e}"
    );
    // One output at the start and one at the end: the timing is the solver's.
    let _ = writeln!(
        s,
        "outputPeriod: {end_time:e}\ncflCondition: 1.0\nnumPhysicalCores: 1"
    );
    let _ = writeln!(
        s,
        "domainMin: [{:e}, {:e}, 0.0]\ndomainMax: [{:e}, {:e}, 0.0]",
        lo[0], lo[1], hi[0], hi[1]
    );
    let _ = writeln!(
        s,
        "defaultDensity: {:e}\nkinematicViscosity: {nu:e}",
        cfg.fluid.density
    );
    let _ = writeln!(
        s,
        "xyz-input: true\ngravity: [{:e}, {:e}, 0.0]\ngravity-norm: 0.0\ngravity-angle: 0",
        g[0], g[1]
    );
    let _ = writeln!(s, "surfaceDetection-numberDensity-threshold: {beta}");
    let _ = writeln!(s, "surfaceDetection-particleDistribution: false\nsurfaceDetection-particleDistribution-threshold: 1.0");
    let _ = writeln!(s, "pressureCalculationMethod: Implicit\ncompressibility: {:e}\nrelaxationCoefficientForPressure: {gamma}\nsoundSpeed: 10.0", p.compressibility);
    let _ = writeln!(
        s,
        "collisionDistanceRatio: {coll_d}\ncoefficientOfRestitution: {coll_e}"
    );
    let _ = writeln!(
        s,
        "radiusRatioForNumberDensity: {}\nradiusRatioForGradient: {}\nradiusRatioForLaplacian: {}",
        r.number_density, r.gradient, r.laplacian
    );
    let _ = writeln!(s, "particlesPath: ./input.csv\noutputVtkInBinary: true");

    let parts = &scene.particles;
    let mut csv = String::with_capacity(parts.len() * 48);
    let _ = writeln!(csv, "0\n{}\ntype,x,y,z,vx,vy,vz", parts.len());
    for i in 0..parts.len() {
        let t = match parts.kind[i] {
            Kind::Fluid => 1,
            Kind::Wall => 2,
            Kind::Dummy => 3,
        };
        let (x, v) = (parts.pos[i], parts.vel[i]);
        let _ = writeln!(csv, "{t},{:e},{:e},0,{:e},{:e},0", x[0], x[1], v[0], v[1]);
    }

    let mut m = vec![
        Mismatch {
            setting: "linear solver",
            mpslab: format!("{:?}", p.solver),
            peer: "Eigen BiCGSTAB, diagonal preconditioner, on the full system (surface rows kept as identity rows)".into(),
        },
        Mismatch {
            setting: "initial guess",
            mpslab: if p.warm_start { "last step's pressure" } else { "zero" }.into(),
            peer: "zero".into(),
        },
        Mismatch {
            setting: "neighbour search",
            mpslab: format!("one Verlet candidate list, skin {} l0, rebuilt when two particles may have moved apart by the skin", variant.neighbours.skin),
            peer: "three full bucket searches per step".into(),
        },
        Mismatch {
            setting: "collision",
            mpslab: "order-independent (Jacobi) velocity exchange, position moved by Δv Δt".into(),
            peer: "sequential (Gauss-Seidel) impulses with a position push by the overlap".into(),
        },
        Mismatch {
            setting: "leaving the box",
            mpslab: "removed at an open edge and counted".into(),
            peer: "turned into a ghost particle outside the domain".into(),
        },
    ];
    if !viscous && matches!(variant.viscosity, ViscosityConfig::Explicit(_)) {
        m.push(Mismatch {
            setting: "viscosity",
            mpslab: "scene names no viscosity effect".into(),
            peer: "kinematicViscosity 0".into(),
        });
    }
    Ok(PeerCase {
        settings_yml: s,
        particles_csv: csv,
        mismatches: m,
    })
}

/// Write [`mps_basic_case`] into `dir` (settings.yml, input.csv, and
/// mismatches.csv: setting, mpslab, MPS-Basic).
pub fn write_mps_basic_case(dir: &Path, case: &PeerCase) -> Result<(), PeerError> {
    std::fs::create_dir_all(dir)?;
    std::fs::write(dir.join("settings.yml"), &case.settings_yml)?;
    std::fs::write(dir.join("input.csv"), &case.particles_csv)?;
    let mut w =
        csv::Writer::from_path(dir.join("mismatches.csv")).map_err(std::io::Error::other)?;
    w.write_record(["setting", "mpslab", "mps_basic"])
        .map_err(std::io::Error::other)?;
    for m in &case.mismatches {
        w.write_record([m.setting, &m.mpslab, &m.peer])
            .map_err(std::io::Error::other)?;
    }
    w.flush()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lobovsky(l0: f64) -> Scene {
        let mut cfg = crate::config::load_scene(Path::new("scenes/lobovsky.toml"), &[]).unwrap();
        cfg.l0 = l0;
        Scene::build(&cfg).unwrap()
    }

    #[test]
    fn peer_case_carries_every_particle_and_the_variant_physics() {
        let scene = lobovsky(0.03);
        let mut v = crate::config::load_variant(Path::new("variants/mps_basic.toml"), &[]).unwrap();
        let case = mps_basic_case(&scene, &v, 2.5e-4, 0.1).unwrap();
        let lines: Vec<&str> = case.particles_csv.lines().collect();
        let n = scene.particles.len();
        assert_eq!(lines[1].parse::<usize>().unwrap(), n);
        assert_eq!(lines.len(), n + 3);
        let fluid = lines[3..].iter().filter(|l| l.starts_with("1,")).count();
        assert_eq!(fluid, scene.particles.count(Kind::Fluid));
        let y = &case.settings_yml;
        assert!(y.contains("compressibility: 4.5e-10"), "{y}");
        assert!(y.contains("radiusRatioForGradient: 2.1"), "{y}");
        assert!(
            y.contains("surfaceDetection-numberDensity-threshold: 0.97"),
            "{y}"
        );
        assert!(y.contains("kinematicViscosity: 1e-6"), "{y}");
        // What the peer cannot express is refused, naming the field.
        v.pressure.gradient = GradientForm::Symmetric;
        let e = mps_basic_case(&scene, &v, 2.5e-4, 0.1)
            .err()
            .unwrap()
            .to_string();
        assert!(e.starts_with("pressure.gradient:"), "{e}");
    }
}
