# Slow cases, excluded from the default suite (scripts/test.sh; --slow runs them):
# the fine Fourey hydrostatic plate (dx = 0.02 m, 5 000 particles, 0.2 s), skipped
# in the default run of its program and run here with --no-skip.
add_test(NAME contact.hydrostatic_plate_fine
         COMMAND test_contact "--source-file=*/contact/hydrostatic_plate.test.cpp" --no-skip "--test-case=*(fine)")
set_tests_properties(contact.hydrostatic_plate_fine PROPERTIES LABELS "contact;slow" TIMEOUT 1800)
