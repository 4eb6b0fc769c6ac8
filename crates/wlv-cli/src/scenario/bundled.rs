//! The scenarios shipped in `scenarios/`, compiled in so `wlv run terrain-2` works anywhere.

/// Name and text of every bundled scenario (a test checks this matches the folder).
pub const BUNDLED: &[(&str, &str)] = &[
    (
        "accel-test",
        include_str!("../../../../scenarios/accel-test.toml"),
    ),
    (
        "course-figure-eight",
        include_str!("../../../../scenarios/course-figure-eight.toml"),
    ),
    (
        "course-rough",
        include_str!("../../../../scenarios/course-rough.toml"),
    ),
    ("day", include_str!("../../../../scenarios/day.toml")),
    (
        "drop-test",
        include_str!("../../../../scenarios/drop-test.toml"),
    ),
    (
        "iso-road-c",
        include_str!("../../../../scenarios/iso-road-c.toml"),
    ),
    (
        "learn-course",
        include_str!("../../../../scenarios/learn-course.toml"),
    ),
    (
        "learn-level",
        include_str!("../../../../scenarios/learn-level.toml"),
    ),
    (
        "light-robot",
        include_str!("../../../../scenarios/light-robot.toml"),
    ),
    (
        "long-run",
        include_str!("../../../../scenarios/long-run.toml"),
    ),
    (
        "pitch-test",
        include_str!("../../../../scenarios/pitch-test.toml"),
    ),
    (
        "roll-test",
        include_str!("../../../../scenarios/roll-test.toml"),
    ),
    (
        "step-test",
        include_str!("../../../../scenarios/step-test.toml"),
    ),
    (
        "terrain-1",
        include_str!("../../../../scenarios/terrain-1.toml"),
    ),
    (
        "terrain-2",
        include_str!("../../../../scenarios/terrain-2.toml"),
    ),
    (
        "terrain-3",
        include_str!("../../../../scenarios/terrain-3.toml"),
    ),
    (
        "turn-in-place",
        include_str!("../../../../scenarios/turn-in-place.toml"),
    ),
];

/// The policy files the bundled scenarios name (`[policy] file`, relative to scenarios/),
/// compiled in with them.
pub const POLICIES: &[(&str, &str)] = &[(
    "policies/level-residual.json",
    include_str!("../../../../scenarios/policies/level-residual.json"),
)];

/// The text of a policy file a bundled scenario names.
pub fn policy(file: &str) -> Option<&'static str> {
    POLICIES.iter().find(|(n, _)| *n == file).map(|(_, t)| *t)
}

/// The text of a bundled scenario.
pub fn find(name: &str) -> Option<&'static str> {
    BUNDLED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// The names of the bundled scenarios.
pub fn names() -> Vec<&'static str> {
    BUNDLED.iter().map(|(n, _)| *n).collect()
}
