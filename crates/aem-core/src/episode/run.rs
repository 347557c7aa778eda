//! Running an episode: [`simulate`], [`rollout`] (recorded), and [`sense`] at one pose.

use super::memo::RawMemo;
use super::options::RolloutOptions;
use super::state::EpisodeState;
use super::trace::{Episode, Outcome, Trace};
use crate::controller::Controller;
use crate::error::Result;
use crate::rng::{Stream, StreamRng};
use crate::room::{Clearance, Room};
use crate::sensor::{NoiseModel, SENSORS};
use crate::zones::ZoneState;

/// Runs an episode of `controller` in `room`; records it when `trace` is given.
pub fn simulate<C: Controller>(
    room: &Room,
    controller: &mut C,
    opts: &RolloutOptions,
    start: Option<[f64; 3]>,
    trace: Option<&mut Trace>,
) -> Result<(Outcome, ZoneState)> {
    simulate_with(room, controller, opts, start, trace, &mut None)
}

/// [`simulate`], its readings taken from and kept in `memo` (lent to the episode and
/// handed back).
pub(crate) fn simulate_with<C: Controller>(
    room: &Room,
    controller: &mut C,
    opts: &RolloutOptions,
    start: Option<[f64; 3]>,
    mut trace: Option<&mut Trace>,
    memo: &mut Option<Box<RawMemo>>,
) -> Result<(Outcome, ZoneState)> {
    let mut ep = EpisodeState::with_memo(room, opts, start, memo.take())?;
    if let Some(t) = trace.as_deref_mut() {
        t.poses.reserve(opts.steps + 1);
        t.actions.reserve(opts.steps);
        t.sensors.reserve(opts.steps);
        t.poses.push(ep.robot().state());
    }
    let shortcut = trace.is_none();
    let mut readings = [0.0; SENSORS];
    for _ in 0..opts.steps {
        let action = ep.step(room, controller, shortcut, &mut readings);
        if shortcut && ep.settled() {
            break; // nothing recorded, and nothing changes any more
        }
        if let Some(t) = trace.as_deref_mut() {
            t.actions.push(action as u8);
            t.sensors.push(readings);
            t.poses.push(ep.robot().state());
        }
    }
    let outcome = ep.outcome(room, opts.steps);
    *memo = ep.lend(None);
    Ok((outcome, ep.into_zones()))
}

/// Runs and records an episode.
pub fn rollout<C: Controller>(
    room: &Room,
    controller: &mut C,
    opts: &RolloutOptions,
    start: Option<[f64; 3]>,
) -> Result<Episode> {
    let mut trace = Trace::default();
    let (outcome, zones) = simulate(room, controller, opts, start, Some(&mut trace))?;
    Ok(Episode {
        trace,
        zones,
        outcome,
    })
}

/// The readings of the sensors of a robot at `pose` (`[x, y, heading]`), a pose the robot
/// can take: in the room, overlapping no shape by more than the contact tolerance (else an
/// [`Error::Argument`](crate::Error::Argument) naming the pose); with
/// `noise = Some((seed, model))`, noisy with the `(seed, index 0)` sensor stream (the stream
/// of the first step of individual 0's episode) under `model`.
pub fn sense(
    room: &Room,
    pose: [f64; 3],
    noise: Option<(u64, NoiseModel)>,
) -> Result<[f64; SENSORS]> {
    let pose = room.check_pose("pose", pose, Clearance::Contact)?;
    let iso = nalgebra::Isometry2::new(nalgebra::Vector2::new(pose[0], pose[1]), pose[2]);
    let mut rng = noise.map(|(seed, model)| (StreamRng::new(seed, 0, Stream::SensorNoise), model));
    let noise = rng.as_mut().map(|(r, model)| (r, *model));
    let mut out = [0.0; SENSORS];
    room.sensors().read(room.geometry(), &iso, noise, &mut out);
    Ok(out)
}
