# Compile-time tests: the sources hold only static_asserts (plus one doctest case so the program
# runs under ctest). Compiling them is the test.
mrfluid_add_test(NAME static_lattice SOURCES static_lattice.cpp LABELS static)
mrfluid_add_test(NAME static_policies SOURCES static_policies.cpp LABELS static)
