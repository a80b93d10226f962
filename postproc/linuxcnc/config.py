"""LinuxCNC configuration from a postproc machine: the ini whose limits are postproc's.

The program postproc writes carries joint words (X Y, X C, X Y C), so every bundled machine
runs on LinuxCNC with ``trivkins``: the cartesian machine as X Y Z, the polar machine as the
joint-space machine X Z C, the redundant one as X Y Z C (the table's turning is already in the
words). Z (plunges and retracts) is not in the machine file; it takes the slowest linear
axis's limits and a ±25 mm travel (``Z_TRAVEL_MM``), which the report states.
"""

from __future__ import annotations

__all__ = ["Z_TRAVEL_MM", "coordinates", "core_hal", "ini_text", "limits_sections", "SAMPLE_SCALE", "sampler_hal", "servo_period_s"]

#: Travel given to the Z axis (not part of the machine file), mm.
Z_TRAVEL_MM = (-25.0, 25.0)
#: Servo cycles per sampling period. LinuxCNC's trajectory planner joins two blocks by a
#: blend arc within the G64 P tolerance and runs no arc in less than about one servo cycle,
#: so sub-µm blends of 50 µm blocks slow the blocks unless the servo period is short: with
#: P = δ/2 on the cartesian machine 36 of 641 blocks are late at 0.25 ms, none at T/40 =
#: 0.125 ms (docs/linuxcnc.md has the whole table).
SERVO_CYCLES_PER_PERIOD = 40


def servo_period_s(machine, cycles: int | None = None) -> float:
    """The controller's servo period: T / ``cycles`` (default ``SERVO_CYCLES_PER_PERIOD``),
    so a block of one sampling period is exactly that many servo cycles."""
    n = SERVO_CYCLES_PER_PERIOD if cycles is None else int(cycles)
    if n < 1:
        raise ValueError(f"servo cycles per sampling period must be >= 1, got {cycles}")
    return machine.sampling_period_s / n


def coordinates(machine) -> str:
    """LinuxCNC's axis letters in joint order: "XYZ", "XZC" or "XYZC"."""
    names = [n for n in machine.joint_names if n != "C"]
    return "".join(names) + "Z" + ("C" if "C" in machine.joint_names else "")


def _z_axis(machine):
    linear = [a for a in machine.axes.values() if not a.rotary]
    return min(a.max_velocity for a in linear), min(a.max_acceleration for a in linear)


def _limits(machine, letter: str) -> tuple[float, float, float, float, str]:
    """(min, max, max velocity, max acceleration, TYPE) of one axis in LinuxCNC units (mm, deg)."""
    if letter == "Z":
        velocity, acceleration = _z_axis(machine)
        return Z_TRAVEL_MM[0], Z_TRAVEL_MM[1], velocity, acceleration, "LINEAR"
    axis = machine.axes[letter]
    travel = axis.travel_display
    if travel is None:  # an endless rotary table: LinuxCNC wants finite limits
        travel = (-1e9, 1e9)
    return (
        float(travel[0]), float(travel[1]), float(axis.to_display(axis.max_velocity)),
        float(axis.to_display(axis.max_acceleration)), "ANGULAR" if axis.rotary else "LINEAR",
    )


def _num(value: float) -> str:
    return f"{value:.12g}"


def limits_sections(machine) -> str:
    """[KINS], [TRAJ] limits, and one [AXIS_L] + [JOINT_n] per axis: the fragment
    ``postproc linuxcnc-ini`` prints (homing without switches: HOME_SEARCH_VEL = 0)."""
    letters = coordinates(machine)
    linear = [_limits(machine, L) for L in letters if L != "C"]
    out = [
        f"# LinuxCNC limits of postproc machine {machine.name!r} ({machine.kinematics}),",
        f"# from {machine.source or 'its machine file'}; Z is not in the machine file:",
        f"# it takes the slowest linear axis's limits and a travel of {Z_TRAVEL_MM[0]:g} .. {Z_TRAVEL_MM[1]:g} mm.",
        "[KINS]",
        f"KINEMATICS = trivkins coordinates={letters}",
        f"JOINTS = {len(letters)}",
        "",
        "[TRAJ]",
        f"COORDINATES = {' '.join(letters)}",
        "LINEAR_UNITS = mm",
        "ANGULAR_UNITS = degree",
        f"MAX_LINEAR_VELOCITY = {_num(max(v for _, _, v, _, _ in linear))}",
        f"MAX_LINEAR_ACCELERATION = {_num(max(a for _, _, _, a, _ in linear))}",
        f"DEFAULT_LINEAR_VELOCITY = {_num(machine.max_feed_mm_s)}",
        f"DEFAULT_LINEAR_ACCELERATION = {_num(max(a for _, _, _, a, _ in linear))}",
    ]
    if "C" in letters:
        _, _, v, a, _ = _limits(machine, "C")
        out += [f"MAX_ANGULAR_VELOCITY = {_num(v)}", f"DEFAULT_ANGULAR_VELOCITY = {_num(v)}"]
    for joint, letter in enumerate(letters):
        lo, hi, v, a, kind = _limits(machine, letter)
        common = [f"MIN_LIMIT = {_num(lo)}", f"MAX_LIMIT = {_num(hi)}", f"MAX_VELOCITY = {_num(v)}",
                  f"MAX_ACCELERATION = {_num(a)}"]
        out += ["", f"[AXIS_{letter}]", *common, "", f"[JOINT_{joint}]", f"TYPE = {kind}", *common,
                "HOME = 0", "HOME_SEARCH_VEL = 0", "HOME_LATCH_VEL = 0", "HOME_SEQUENCE = 0",
                "FERROR = 1", "MIN_FERROR = 1"]
    return "\n".join(out) + "\n"


def core_hal(letters: str) -> str:
    """HAL file of a simulated machine (hallib's core_sim.hal for any number of joints):
    kinematics, motion controller, every joint's position command looped back as its
    feedback, estop and tool-change loopbacks."""
    n = len(letters)
    lines = [
        "loadrt [KINS]KINEMATICS",
        "loadrt [EMCMOT]EMCMOT base_period_nsec=[EMCMOT]BASE_PERIOD servo_period_nsec=[EMCMOT]SERVO_PERIOD "
        "num_joints=[KINS]JOINTS",
        "addf motion-command-handler servo-thread",
        "addf motion-controller servo-thread",
    ]
    lines += [f"net postproc-pos{j} joint.{j}.motor-pos-cmd => joint.{j}.motor-pos-fb" for j in range(n)]
    lines += [
        "net estop-loop iocontrol.0.user-enable-out iocontrol.0.emc-enable-in",
        "net tool-prep-loop iocontrol.0.tool-prepare iocontrol.0.tool-prepared",
        "net tool-change-loop iocontrol.0.tool-change iocontrol.0.tool-changed",
    ]
    return "\n".join(lines) + "\n"


def ini_text(machine, display: str = "./postproc-ui.py", halfiles=("postproc-core.hal", "postproc-sampler.hal"),
             servo_cycles: int | None = None) -> str:
    """A whole simulated-machine ini (headless: ``display`` is the run script) with the
    machine's limits; the servo thread runs at ``servo_period_s``."""
    servo_ns = round(servo_period_s(machine, servo_cycles) * 1e9)
    head = [
        "# postproc: simulated LinuxCNC machine for the execution harness",
        "[EMC]", "VERSION = 1.1", f"MACHINE = postproc-{machine.name}", "DEBUG = 0", "",
        "[DISPLAY]", f"DISPLAY = {display}", "CYCLE_TIME = 0.01", "",
        "[TASK]", "TASK = milltask", "CYCLE_TIME = 0.001", "",
        "[RS274NGC]", "PARAMETER_FILE = postproc.var", "",
        "[EMCMOT]", "EMCMOT = motmod", "COMM_TIMEOUT = 1.0", "BASE_PERIOD = 0", f"SERVO_PERIOD = {servo_ns}", "",
        "[EMCIO]", "EMCIO = io", "CYCLE_TIME = 0.100", "TOOL_TABLE = postproc.tbl", "",
        "[HAL]", *(f"HALFILE = {h}" for h in halfiles), "",
    ]
    return "\n".join(head) + limits_sections(machine)


#: The sampled joints are scaled by this before ``halsampler`` prints them with 6 decimals,
#: so they are read to 1e-9 mm (1e-9 deg), not 1e-6.
SAMPLE_SCALE = 1000.0


def sampler_hal(letters: str, depth: int = 100000, sources: list[str] | None = None, extra: bool = True,
                thread: str = "servo-thread", scaled: bool = True) -> str:
    """HAL file: a ``sampler`` on the servo thread recording every joint's position command
    (``sources``, default ``joint.N.pos-cmd``), each scaled by ``SAMPLE_SCALE`` (unless not
    ``scaled``: a user's configuration may have loaded the ``scale`` component already), and
    with ``extra`` ``motion.program-line`` and ``motion.current-vel`` (``halsampler -c 0 -t``)."""
    n = len(letters)
    sources = sources or [f"joint.{j}.pos-cmd" for j in range(n)]
    names = ",".join(f"postproc-scale{j}" for j in range(n))
    cfg = "f" * n + ("sf" if extra else "")
    lines = [f"loadrt sampler depth={depth} cfg={cfg}"]
    if not scaled:
        lines += [f"net postproc-j{j} {sources[j]} => sampler.0.pin.{j}" for j in range(n)]
        n_scaled = 0
    else:
        lines.insert(0, f"loadrt scale names={names}")
        n_scaled = n
    for j in range(n_scaled):
        lines += [f"addf postproc-scale{j} {thread}", f"setp postproc-scale{j}.gain {SAMPLE_SCALE:g}",
                  f"net postproc-j{j} {sources[j]} => postproc-scale{j}.in",
                  f"net postproc-j{j}-scaled postproc-scale{j}.out => sampler.0.pin.{j}"]
    lines.append(f"addf sampler.0 {thread}")
    if extra:
        lines += [f"net postproc-line motion.program-line => sampler.0.pin.{n}",
                  f"net postproc-vel motion.current-vel => sampler.0.pin.{n + 1}"]
    return "\n".join(lines) + "\n"
