"""The limits the comparisons fly under (docs/controllers.md, "Limits"), shared by scripts/reproduce.py and
scripts/campaign_doc.py.

Every position law ends in a thrust vector with a tilt limit and a least vertical specific thrust. [P]'s
laws have theirs in `controller.position` (paper-notes C4, C5); the baselines have their own tables, whose
defaults are their sources' (PX4's MPC_TILTMAX_AIR and MPC_THR_MIN) or, where the source has none ([L]),
[P]'s. The common set is [P]'s: a pair "at the common limits" flies with its own table set to
`controller.position`'s values, read from the scenario flown (never copied here). The other limits of a
baseline have no counterpart in [P]'s laws and stay the baseline's in both runs (docs/controllers.md).
"""

COMMON_TABLE = "position"  # [P]'s laws: controller.position.max_tilt_rad, .min_vertical_accel_mps2
COMMON_KEYS = ("max_tilt_rad", "min_vertical_accel_mps2")
# The position laws that are not [P]'s, and the table of their thrust-vector limits. A pair is named
# "<position law>-<attitude law>", or by its law alone ("px4"): its position law is the name's first part.
OWN_TABLES = {"px4": "px4_position.limits", "lee": "geometric_position.limits"}


def position_law(controller):
    """The position law of a pair's name: "px4-indi" -> "px4", "bb-fbsmc" -> "bb", "px4" -> "px4"."""
    return (controller or "").split("-")[0]


def own_table(controller):
    """The scenario table (under `controller.`) of `controller`'s thrust-vector limits: its position law's
    table in OWN_TABLES, else [P]'s."""
    return OWN_TABLES.get(position_law(controller), COMMON_TABLE)


def has_own_table(controller):
    """Whether `controller`'s position law has a limits table of its own (so it may differ from the common set)."""
    return own_table(controller) != COMMON_TABLE


# PX4's own loop rates (docs/controllers.md, "Limits"): the rate loop at the gyro's publication rate
# (IMU_GYRO_RATEMAX, 400 Hz), the attitude loop at vehicle_attitude's (IMU_INTEG_RATE, 200 Hz), the position
# and velocity loop at vehicle_local_position's (EKF2's update period, 10 ms). The comparisons run every loop
# of every pair at its control rate; the pairs whose every loop is PX4's also fly at these.
PX4_LOOP_RATES_HZ = {"control_rate_hz": 400, "attitude_rate_hz": 200, "position_rate_hz": 100}
OWN_LOOP_RATES = {"px4": PX4_LOOP_RATES_HZ}


def own_loop_rates(controller):
    """{control_rate_hz, attitude_rate_hz, position_rate_hz} of a pair whose every loop comes from a source
    with loop rates of its own, else None."""
    return OWN_LOOP_RATES.get(controller)


def describe_rates(rates):
    """'rate loop 400 Hz, attitude 200 Hz, position 100 Hz'."""
    return (f"rate loop {rates['control_rate_hz']:g} Hz, attitude {rates['attitude_rate_hz']:g} Hz, "
            f"position {rates['position_rate_hz']:g} Hz")


def _table(scenario, dotted):
    t = scenario["controller"]
    for part in dotted.split("."):
        t = t[part]
    return t


def limits_of(scenario, controller):
    """{key: value} of the thrust-vector limits `controller` flies with in `scenario` (a loaded TOML dict,
    e.g. of `bioquad_sim --dump-scenario`)."""
    t = _table(scenario, own_table(controller))
    return {k: t[k] for k in COMMON_KEYS}


def common_limits(scenario):
    return limits_of(scenario, None)


def differing(scenario, controllers):
    """The controllers whose own limits differ from the common set, in the order given."""
    common = common_limits(scenario)
    return [c for c in controllers if limits_of(scenario, c) != common]


def common_sets(scenario, controller):
    """`KEY=VALUE` settings (bioquad_sim --set) that fly `controller` at the common limits."""
    table = own_table(controller)
    return [f"controller.{table}.{k}={v!r}" for k, v in common_limits(scenario).items()]


def describe(values):
    """'tilt 45°, f_z >= 3.79 m/s²' for {key: value}."""
    import math
    return (f"tilt {math.degrees(values['max_tilt_rad']):.3g}°, "
            f"f_z ≥ {values['min_vertical_accel_mps2']:.3g} m/s²")
