//! The hydraulic-jump benchmark (the seed study, Yulianto 2023, after López
//! et al. 2010): a sweep of variants × cases × resolutions run resumably and
//! shardably ([`sweep`]), each run measured by the jump observer
//! ([`measure`]), compared with the published data ([`reference`],
//! [`accuracy`]) and written up ([`report`]). Its geometry is a scene kind,
//! [`crate::geometry::hydraulic_jump`], so that any scene file may use it.

pub mod accuracy;
pub mod measure;
pub mod reference;
pub mod report;
pub mod sensitivity;
pub mod snapshots;
pub mod sweep;
