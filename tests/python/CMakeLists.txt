# The Python package's tests (pytest, Debian's python3-pytest), one ctest
# entry per file, run against the build tree's package.
foreach(t library env gym examples concurrency python_policy typing peers fig6)
  add_test(NAME python_${t}
    COMMAND ${MNAV_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(python_${t} PROPERTIES LABELS "python" TIMEOUT 900
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MNAV_BIN=$<TARGET_FILE:mnav>;MNAV_TEST_PLUGIN_DIR=${PROJECT_BINARY_DIR}/tests/apps/good;MNAV_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1")
endforeach()

# The wheel ./dev wheel built (build/dist/), installed into a fresh venv.
add_test(NAME python_wheel_install
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/wheel_install.sh ${PROJECT_BINARY_DIR}/dist ${PROJECT_BINARY_DIR}/wheelhouse)
set_tests_properties(python_wheel_install PROPERTIES LABELS "python" TIMEOUT 900)

# mnav.bench(comm=MPI.COMM_WORLD) under mpirun -np 2 (docs/distributed.md).
if(MNAV_MPIRUN)
  add_test(NAME python_mpi_bench
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_bench.sh ${MNAV_PYTHON} ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_mpi_bench PROPERTIES LABELS "python;mpi" TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;OMP_NUM_THREADS=1")
endif()
