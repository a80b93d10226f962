#!/usr/bin/python3
"""Headless LinuxCNC "display" for postproc's execution harness (runs in the config folder).

Starts ``halsampler`` on the sampler's FIFO, resets estop, turns the machine on, homes all
joints (no switches), runs ``program.ngc`` in auto mode, waits until the interpreter is idle
and the motion queue empty, stops the sampler and writes ``result.json`` (state, errors).
LinuxCNC shuts down when this script exits.
"""
import json
import os
import subprocess
import time

import linuxcnc

here = os.path.dirname(os.path.abspath(__file__))
result = {"ok": False, "errors": [], "stage": "start"}
command, status, errors = linuxcnc.command(), linuxcnc.stat(), linuxcnc.error_channel()
timeout_s = float(os.environ.get("POSTPROC_RUN_TIMEOUT_S", "600"))


def drain_errors():
    while True:
        message = errors.poll()
        if not message:
            return
        result["errors"].append(str(message[1]))


def wait(condition, seconds, what):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        status.poll()
        drain_errors()
        if condition():
            return
        time.sleep(0.005)
    raise TimeoutError(f"timed out waiting for {what}")


sampler = None
try:
    with open(os.path.join(here, "samples.txt"), "w") as samples:
        sampler = subprocess.Popen(["halsampler", "-c", "0", "-t"], stdout=samples)
        result["stage"] = "machine on"
        command.state(linuxcnc.STATE_ESTOP_RESET)
        command.state(linuxcnc.STATE_ON)
        wait(lambda: status.task_state == linuxcnc.STATE_ON, 10, "machine on")
        result["stage"] = "homing"
        command.mode(linuxcnc.MODE_MANUAL)
        command.wait_complete()
        command.teleop_enable(0)
        command.wait_complete()
        command.home(-1)
        wait(lambda: all(status.homed[j] for j in range(status.joints)), 10, "homing")
        result["stage"] = "program"
        command.mode(linuxcnc.MODE_AUTO)
        command.wait_complete()
        command.program_open(os.path.join(here, "program.ngc"))
        command.wait_complete()
        command.auto(linuxcnc.AUTO_RUN, 0)
        wait(lambda: status.interp_state != linuxcnc.INTERP_IDLE, 10, "the program to start")
        wait(lambda: status.interp_state == linuxcnc.INTERP_IDLE and status.queue == 0
             and status.inpos, timeout_s, "the program to end")
        time.sleep(0.2)  # a few more servo periods at rest
        status.poll()
        result["task_state"] = status.task_state
        result["ok"] = not any("error" in e.lower() for e in result["errors"])
        result["stage"] = "done"
except Exception as error:  # reported to the harness, which raises it
    result["errors"].append(f"{type(error).__name__}: {error}")
finally:
    if sampler is not None:
        time.sleep(0.1)
        sampler.terminate()
        sampler.wait()
    drain_errors()
    with open(os.path.join(here, "result.json"), "w") as out:
        json.dump(result, out)
    try:
        command.state(linuxcnc.STATE_OFF)
    except Exception:
        pass
