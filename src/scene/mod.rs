//! A built scene: a scene file's particles, the space they live in and the
//! regions its effects act on, ready to be simulated.

use crate::config::scene::SceneConfig;
use crate::config::ConfigError;
use crate::geometry::{self, GeometryError, Regions};
use crate::neighbours::Space;
use crate::particles::Particles;

/// A built scene, ready to be simulated.
#[derive(Clone, Debug)]
pub struct Scene {
    pub config: SceneConfig,
    pub particles: Particles,
    pub space: Space,
    /// Regions the effects act on (the scene's own outflow regions, else the geometry's).
    pub regions: Regions,
    /// The geometry's open channel, if it has one.
    pub channel: Option<geometry::OpenChannel>,
}

impl Scene {
    pub fn build(config: &SceneConfig) -> Result<Self, GeometryError> {
        let l0 = config.l0;
        let (mut particles, space) = geometry::rasterise(&config.geometry.blocks(l0), l0)?;
        if let Some(p) = &config.perturbation {
            p.apply(&mut particles, l0);
        }
        let channel = config.geometry.view().channel(l0);
        match (channel, config.effects.open_channel.is_some()) {
            (Some(ch), true) => crate::effects::OpenChannelEffect::mark_buffers(&ch, &mut particles),
            (Some(_), false) => {
                return Err(GeometryError::new(
                    "effects.open_channel",
                    "this geometry is an open channel: the scene must name open_channel = {} in [effects]",
                ))
            }
            (None, true) => {
                return Err(GeometryError::new(
                    "effects.open_channel",
                    "needs a geometry with an open channel (kind = \"classical_jump\")",
                ))
            }
            (None, false) => {}
        }
        let mut regions = config.geometry.regions();
        if let Some(o) = &config.effects.outflow {
            if !o.regions.is_empty() {
                regions.outflow = o.regions.clone();
            }
        }
        Ok(Self {
            config: config.clone(),
            particles,
            space,
            regions,
            channel,
        })
    }

    /// Build a scene, turning geometry errors into config errors naming the file.
    pub fn from_file(cfg: &SceneConfig, file: &str) -> Result<Self, ConfigError> {
        Self::build(cfg).map_err(|e| ConfigError::Invalid {
            file: file.into(),
            at: String::new(),
            field: e.field,
            message: e.message,
        })
    }

    /// The hydraulic-jump layout, when the scene is the hydraulic-jump geometry.
    pub fn jump_layout(&self) -> Option<geometry::JumpLayout> {
        match &self.config.geometry {
            geometry::GeometryConfig::HydraulicJump(g) => Some(g.layout()),
            _ => None,
        }
    }
}
