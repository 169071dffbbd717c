# VTK read-back: a small writer program writes particles (a .pvd series), a quad
# mesh and a block of hexahedra, then VTK's own reader (python3-vtk9) reads them back and compares.
add_executable(io_vtk_writer "${CMAKE_CURRENT_LIST_DIR}/vtk_writer_main.cpp")
target_link_libraries(io_vtk_writer PRIVATE sphfem_dev)
set(_io_vtk_out "${PROJECT_BINARY_DIR}/io_vtk_readback")
add_test(NAME io.vtk_readback
         COMMAND bash -c "\"$1\" \"$2\" && /usr/bin/python3 \"$3\" \"$2/expected.json\" \"$2/fluid.pvd\" \"$2/plate.vtu\" \"$2/block.vtu\""
                 vtk_readback $<TARGET_FILE:io_vtk_writer> "${_io_vtk_out}"
                 "${CMAKE_CURRENT_LIST_DIR}/read_vtu.py")
set_tests_properties(io.vtk_readback PROPERTIES LABELS io TIMEOUT 120)

# The plate frames of a coupled run, read back with VTK: sphfem-run on the small
# quick_plate scene until 0.2 s (the surge reaches the plate at 0.16 s; 800
# particles, about 6 s of CPU), then read_plate_vtu.py checks every structure frame
# against the scene (mesh, undeformed nodes, clamped side, no inverted quad, at
# rest at t = 0, tip displacement equal to tip.csv).
if(SPHFEM_BUILD_EXAMPLES)
  set(_io_plate_out "${PROJECT_BINARY_DIR}/io_plate_vtu_readback")
  add_test(NAME io.plate_vtu_readback
           COMMAND bash -c "rm -rf \"$2\" && \"$1\" \"$3\" --quick --end-time 0.2 --no-plots --threads 1 --out \"$2\" > \"$2.log\" && /usr/bin/python3 \"$4\" \"$2\" \"$3\""
                   plate_vtu_readback $<TARGET_FILE:sphfem-run> "${_io_plate_out}"
                   "${PROJECT_SOURCE_DIR}/examples/scenes/quick_plate.json" "${CMAKE_CURRENT_LIST_DIR}/read_plate_vtu.py")
  set_tests_properties(io.plate_vtu_readback PROPERTIES LABELS io TIMEOUT 300)
endif()
