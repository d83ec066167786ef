//! The app without a window: the panel (egui_kittest) and the physics thread.
//!
//! One binary, its tests by what they cover: the panel, the physics thread, the
//! link counts, the timeline, recordings.

#[path = "../common/mod.rs"]
mod common;

mod links;
mod panel;
mod physics_thread;
mod recording;
mod timeline;

use common::panel::*;
use common::{probe, shipped, wait_for};

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use std::time::Duration;
use tetherquad::app::panel::{Action, Panel, SHIPPED};
use tetherquad::app::physics_thread::{Command, PhysicsThread, PlotPoint, Rate};
use tetherquad::app::plots::History;
use tetherquad::app::window::{ViewSync, dispatch, pull_plots};
use tetherquad::physics::controller::{ControllerConfig, Mode};
use tetherquad::physics::scenario::Scenario;
use tetherquad::physics::sim::Simulation;
use tetherquad::physics::so3::V3;
