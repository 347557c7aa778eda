//! aem-core: the simulator of aemrs — a Khepera robot with eight IR sensors and four AEM
//! actions exploring square rooms of walls and circular obstacles, its zone-coverage
//! fitness, and parallel evaluation of populations of 8-5-2 network controllers.
//!
//! Units: millimetres and radians (CCW from +x), origin at the room's lower-left corner.
#![warn(missing_docs)]

pub mod batch;
pub mod controller;
pub mod episode;
pub mod error;
pub mod evaluate;
pub mod fitness;
pub mod geometry;
pub mod motion;
pub mod parallel;
pub mod reach;
pub mod rng;
pub mod robot;
pub mod room;
pub mod sensor;
pub mod zones;

pub use batch::{Batch, EnvOutput, EnvSpec, MAX_ENVS, Reset};
pub use controller::{ActionList, BASELINES, Baseline, Controller, GENOME_SIZE, Network, baseline};
pub use episode as rollout;
pub use episode::{
    DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, Episode, MAX_ACTUATOR_NOISE, MAX_STEPS, MODEL_VERSION,
    Outcome, RolloutOptions, Trace, rollout, sense, simulate,
};
pub use error::{Error, Result};
pub use evaluate::{
    Evaluation, MAX_POPULATION, MAX_THREADS, MAX_TRIALS, POLL, evaluate, evaluate_interruptible,
};
pub use fitness::FitnessRule;
pub use motion::{Contacts, StartHeading};
pub use robot::{Action, ActionIndex, Model, Robot, RobotSpec};
pub use room::sets::{BUNDLED_ROOMS, DEFAULT_ROOM_SET, ROOM_SETS, RoomSet};
pub use room::{Clearance, Room, RoomSpec, file as room_file, sets as room_set};
pub use sensor::{MAX_SENSOR_RANGE, NoiseModel, SensorArray, SensorModel, SensorSpec};
