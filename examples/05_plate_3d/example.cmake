# The 2-D/3-D consistency check, `05_plate_3d --extruded --quick` (the paper's scene
# extruded 4 dx in depth against the same scene in 2-D at the same dx and dt), is the
# scene examples/scenes/plate_10mm_extruded_3d.json: the test
# example.sphfem-run.three_d.extruded runs it --quick, gives the same peak tip to the
# printed digits, and also compares the plates' frequencies (docs/3d.md). It is not
# run a second time here; the default --quick of this example runs under ctest as
# every example's does.
