"""Verification against measured runs: comparison, calibration, the mounting check and a
roller-level virtual testbed (MuJoCo, optional).

Modules: :mod:`~mecanum.verify.measured` (the run every source produces);
:mod:`~mecanum.verify.testbed` (the roller-level MuJoCo testbed: MJCF model, runs as
measured runs, the strafe ratio against the number of rollers);
:mod:`~mecanum.verify.compare` (odometry and the voltage-driven dynamics against the ground
truth: errors, drift per metre, segment statistics, the slip signal);
:mod:`~mecanum.verify.calibrate` (least-squares identification of effective radii, roller
angles, lever arms, strafe efficiency, motor constants and friction, with uncertainties and
identifiability warnings); :mod:`~mecanum.verify.synthetic` (seeded synthetic runs of a robot
with known parameters, for tests and examples); :mod:`~mecanum.verify.logs` (realistic logs:
encoder and tracker streams with counts, offsets, outliers, dropouts, bunched stamps and slip);
:mod:`~mecanum.verify.diagnostics` (stream statistics, the stream offset, quantisation, jitter,
ground-truth screening, slip episodes, the window); :mod:`~mecanum.verify.nuisance` (the
tracker's heading and marker offsets); :mod:`~mecanum.verify.metrics` (ATE and RPE).
"""
