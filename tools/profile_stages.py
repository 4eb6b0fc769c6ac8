"""Groups callgrind_annotate's inclusive listing (stdin) by the plant's stages: each stage is
the function(s) whose inclusive cost it is. Prints a Markdown table, instructions a control
period and per cent of the whole period. Argument: the periods profiled."""

import re
import sys

periods = int(sys.argv[1])
cost = {}
for line in sys.stdin:
    m = re.match(r"^\s*([\d,]+) \(\s*[\d.]+%\)\s+(.*)$", line)
    if not m:
        continue
    n, name = int(m.group(1).replace(",", "")), m.group(2)
    cost.setdefault(name, n)


def stage(*patterns):
    """The largest inclusive cost of a function matching each pattern, summed."""
    total = 0
    for p in patterns:
        found = [n for name, n in cost.items() if p in name]
        total += max(found, default=0)
    return total


rows = [
    ("the whole control period (one physics step and one software step)", ("profile_step::control_period",)),
    ("rapier's step", ("PhysicsWorld::step",)),
    ("- collision detection (broad and narrow phase)", ("::detect_collisions",)),
    ("  - the wheels against the terrain's trimesh (contact manifolds)", ("contact_manifolds_trimesh_shape_shapes",)),
    ("    - of which the ball against each triangle", ("contact_manifolds_convex_ball::contact_manifold_convex_ball",)),
    ("  - the broad phase (the BVH's update)", ("BroadPhaseBvh>::update",)),
    ("- the island solver (constraints, the multibody, the iterations)", ("StagedIslandSolver>::init_and_solve",)),
    ("  - contact constraints built", ("GenericContactConstraintBuilder::generate",)),
    ("  - the multibody's mass matrix", ("Multibody::update_mass_matrix",)),
    ("  - the multibody's Jacobians", ("Multibody::fill_jacobians",)),
    ("  - the multibody's forward kinematics", ("Multibody::forward_kinematics_forming",)),
    ("  - the multibody's accelerations (bias forces)", ("Multibody::update_acceleration",)),
    ("  - the mass matrix's factorization's solves", ("MassFactorization::solve_mut",)),
    ("  - the solver's velocity passes (iterations)", ("staged_island_solver::solve::solve_pass",)),
    ("  - the joints' integration", ("MultibodyJoint::integrate",)),
    ("the robot's software (wlv-ctrl: controller, estimator)", ("OnBoard<T>>::step",)),
    ("the sensors (the readings and their model)", ("Simulation::read_sensors", "SensorPipeline::process")),
    ("memset and memcpy (all callers)", ("__memset_avx2_unaligned_erms", "__memcpy_avx_unaligned_erms")),
    ("the allocator (all callers)", ("malloc.c:realloc", "malloc.c:_int_malloc", "malloc.c:_int_free", "malloc.c:posix_memalign")),
]
whole = stage("profile_step::control_period") or 1
print(f"| stage | instructions a period | share |\n|---|---|---|")
for label, patterns in rows:
    n = stage(*patterns)
    print(f"| {label} | {n / periods:,.0f} | {100.0 * n / whole:.1f} % |")
