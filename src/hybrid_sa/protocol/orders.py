"""The two cross-node orders a graph's parameters keep (docs/parameters.md, docs/architecture.md "Timeouts"):
the timeouts and the speed limits, each named "node/key" (config/<node>.yaml), with their checks."""

import itertools

# Cross-node timeouts [s wall], shortest first: each stage gives up on its input before the stage
# downstream gives up on it, so a zero command, not a fallback, ends a tick.
TIMEOUT_ORDER = ("sc/weights_wait", "blend/timeout", "blend/user_timeout", "ur_control/lockstep_timeout")

# Cross-node speed limits [m/s] by stage, upstream first (docs/security.md): what a stage sends must pass
# the check of every stage after it (the input nodes feed SC and CA, SC feeds CA in "direct" and the
# blend, CA the blend, any of them the simulator), so every limit is at most every later stage's;
# otherwise commands near the limit become zeroed ticks and "too fast" warnings downstream.
SPEED_ORDER = (
    ("myo_control/max_speed", "keyboard_teleop/max_speed", "sim_input/speed"),
    ("sc/max_speed",),
    ("ca/max_speed",),
    ("blend/max_speed",),
    ("ur_control/max_speed",),
)

ORDERED_KEYS = TIMEOUT_ORDER + tuple(itertools.chain(*SPEED_ORDER))  # every "node/key" either order reads


def timeout_order_problem(values):
    """Why the timeouts {"node/key": seconds} (absent ones skipped) break TIMEOUT_ORDER, or None."""
    present = [(k, values[k]) for k in TIMEOUT_ORDER if values.get(k) is not None]
    for (a, va), (b, vb) in zip(present, present[1:]):
        if not va < vb:
            return "%s (%r s) must be below %s (%r s); order: %s" % (a, va, b, vb, " < ".join(TIMEOUT_ORDER))
    return None


def speed_order_problem(values):
    """Why the speed limits {"node/key": m/s} (absent ones skipped) break SPEED_ORDER, or None; the pair of
    nearest stages is named first (the one whose limit was most likely meant)."""
    present = [[(k, values[k]) for k in stage if values.get(k) is not None] for stage in SPEED_ORDER]
    for gap in range(1, len(present)):
        for upstream, downstream in zip(present, present[gap:]):
            for (a, va), (b, vb) in itertools.product(upstream, downstream):
                if not va <= vb:
                    return "%s (%r m/s) must be at most %s (%r m/s); order: %s" % (
                        a,
                        va,
                        b,
                        vb,
                        " <= ".join(", ".join(stage) for stage in SPEED_ORDER),
                    )
    return None
