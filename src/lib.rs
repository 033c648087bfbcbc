//! mpslab: a Moving Particle Semi-implicit framework for comparing solver
//! variants on free-surface flows.
//!
//! Modules from the ground up (each imports only from the ones above it in
//! this list; see ARCHITECTURE.md for the layers):

// Foundation: the dimension, parallel reductions, self-describing choices, report writing.
pub mod choice;
pub mod math;
pub mod par;
pub mod report;

// Data and algorithms.
pub mod io;
pub mod kernel;
pub mod linsolve;
pub mod particles;

// Space: neighbours, sparse systems over particles, geometry.
pub mod geometry;
pub mod neighbours;
pub mod system;

// The stages of the physics and what a scene may name.
pub mod constants;
pub mod effects;
pub mod free_surface;
pub mod pressure;
pub mod probes;
pub mod shifting;
pub mod time_step;
pub mod viscosity;

// Configuration files (the assembly of every described part), built scenes.
pub mod config;
pub mod scene;

// The step, the observers around it, the time loop.
pub mod observe;
pub mod run;
pub mod sim;

// Studies and the command line.
pub mod cli;
pub mod studies;
