//! The model options of `RolloutOptions` (contacts, ...): each is deterministic — the same
//! seed gives the same bits on one or two threads, and `evaluate` (pose-cache shortcuts)
//! equals recorded rollouts — and each changes the episodes of evolved robots.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::{
    Contacts, GENOME_SIZE, Network, RolloutOptions, Room, StartHeading, evaluate, rollout,
};

/// `opts` is deterministic in rooms 1 and 6 for random and evolved robots; returns the
/// fitnesses.
fn deterministic(opts: &RolloutOptions) -> Vec<f64> {
    let mut g = populations::random(6, 7);
    g.extend(populations::thin(&populations::defaults(2, 0), 25));
    let mut all = Vec::new();
    for n in [1, 6] {
        let room = Room::bundled(n).unwrap();
        let one = evaluate(&room, &g, opts, Some(1)).unwrap();
        let two = evaluate(&room, &g, opts, Some(2)).unwrap();
        assert_eq!(one, two, "room {n}: 1 vs 2 threads");
        for (i, chunk) in g.chunks(GENOME_SIZE).enumerate() {
            let o = RolloutOptions {
                index: i as u64,
                ..*opts
            };
            let ep = rollout(&room, &mut Network::new(chunk).unwrap(), &o, None).unwrap();
            assert_eq!(
                ep.outcome.fitness.to_bits(),
                one[i].to_bits(),
                "room {n}, individual {i}: evaluate vs rollout"
            );
        }
        all.extend(one);
    }
    all
}

fn base() -> RolloutOptions {
    RolloutOptions {
        steps: 300,
        seed: 5,
        ..RolloutOptions::default()
    }
}

#[test]
fn sliding_contacts_are_deterministic_and_change_episodes() {
    let slide = RolloutOptions {
        contacts: Contacts::Slide,
        ..base()
    };
    assert_ne!(deterministic(&slide), deterministic(&base()));
}

#[test]
fn longer_sensor_rays_are_deterministic_and_change_episodes() {
    let longer = RolloutOptions {
        sensor_range: Some(100.0),
        ..base()
    };
    let same = RolloutOptions {
        sensor_range: Some(50.0),
        ..base()
    };
    assert_eq!(
        deterministic(&same),
        deterministic(&base()),
        "50 mm is the default"
    );
    assert_ne!(deterministic(&longer), deterministic(&base()));
}

#[test]
fn a_random_start_heading_is_deterministic_and_changes_episodes() {
    let random = RolloutOptions {
        start_heading: StartHeading::Random,
        ..base()
    };
    assert_ne!(deterministic(&random), deterministic(&base()));
}

#[test]
fn actuator_noise_is_deterministic_and_changes_episodes() {
    let noisy = RolloutOptions {
        actuator_noise: 0.05,
        ..base()
    };
    let none = RolloutOptions {
        actuator_noise: 0.0,
        ..base()
    };
    assert_eq!(deterministic(&none), deterministic(&base()));
    assert_ne!(deterministic(&noisy), deterministic(&base()));
    // with every other option too
    let all = RolloutOptions {
        contacts: Contacts::Slide,
        sensor_range: Some(100.0),
        start_heading: StartHeading::Random,
        ..noisy
    };
    assert_ne!(deterministic(&all), deterministic(&noisy));
}
