# VTK read-back: a small writer program writes particles (a .pvd series) and a quad
# mesh, then VTK's own reader (python3-vtk9) reads them back and compares.
add_executable(io_vtk_writer "${CMAKE_CURRENT_LIST_DIR}/vtk_writer_main.cpp")
target_link_libraries(io_vtk_writer PRIVATE sphfem_dev)
set(_io_vtk_out "${PROJECT_BINARY_DIR}/io_vtk_readback")
add_test(NAME io.vtk_readback
         COMMAND bash -c "\"$1\" \"$2\" && /usr/bin/python3 \"$3\" \"$2/expected.json\" \"$2/fluid.pvd\" \"$2/plate.vtu\""
                 vtk_readback $<TARGET_FILE:io_vtk_writer> "${_io_vtk_out}"
                 "${CMAKE_CURRENT_LIST_DIR}/read_vtu.py")
set_tests_properties(io.vtk_readback PROPERTIES LABELS io TIMEOUT 120)
