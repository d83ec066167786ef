//! The physics layer: plain functions of state and parameters (f64,
//! nalgebra), no GPU, no UI, no threads.

pub mod controller;
pub mod dynamics;
pub mod elastic;
pub mod energy;
pub mod environment;
pub mod ground;
pub mod hanging;
mod lanes;
pub(crate) mod lanes_chain;
pub mod linearization;
pub mod lqr;
pub mod model;
pub mod pull;
pub mod reel;
pub mod reference;
pub mod rotors;
pub mod run;
pub mod scenario;
pub mod sensors;
pub mod sim;
pub mod so3;
pub mod stability;
pub mod state;
pub mod trajectory;
pub mod winch;
