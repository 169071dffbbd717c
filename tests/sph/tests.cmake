# The SPH tests run many short OpenMP regions per step. Threads that busy-wait at the
# barriers (libgomp's default) burn whole time slices when the 2 cores are shared, which
# multiplied the CPU time of test_sph_validation by ~50 under load; sleeping waiters
# cost nothing and change no result (pair loops gather, so any schedule is identical).
set_tests_properties(sph.kernels sph.cell_list sph.fluid sph.validation
                     PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE")
