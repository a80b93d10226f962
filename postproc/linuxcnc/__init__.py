"""Running postproc's programs on LinuxCNC: the simulated-controller harness
(``run_program``, ``measure``), the ini limits of a machine (``config``) and the HAL stream."""
