# The scripts' tests (Python unittest), run by ctest through Debian's own interpreter: the python3
# first on PATH may be another one (pyenv) without python3-numpy / python3-matplotlib.
find_program(LOOPBENCH_PYTHON NAMES python3 HINTS /usr/bin NO_DEFAULT_PATH
             DOC "Debian's python3 with numpy and matplotlib, for scripts/ and its tests")
set(scripts_python_ok FALSE)
if(LOOPBENCH_PYTHON)
  execute_process(COMMAND ${LOOPBENCH_PYTHON} -c "import numpy, matplotlib"
                  RESULT_VARIABLE scripts_python_rc OUTPUT_QUIET ERROR_QUIET)
  if(scripts_python_rc EQUAL 0)
    set(scripts_python_ok TRUE)
  endif()
endif()
if(NOT scripts_python_ok)
  message(WARNING "scripts tests disabled: /usr/bin/python3 with numpy and matplotlib not found "
                  "(bash scripts/setup.sh installs python3-numpy python3-matplotlib)")
  return()
endif()

# One ctest entry per test module, so ctest -j runs them side by side.
foreach(module grid sweep regress slurm_backend table1 experiment loop_misses sequence_evidence)
  add_test(NAME scripts_${module}
           COMMAND ${LOOPBENCH_PYTHON} -m unittest -v test_${module}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  # CI=1: the runner's progress line stays off; MPLBACKEND: no display is ever needed.
  set_tests_properties(scripts_${module} PROPERTIES ENVIRONMENT "CI=1;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
                       TIMEOUT 300 LABELS scripts)
endforeach()

# The slurm backend against a real single-node Slurm on loopback: installs slurm-wlm and munge
# when missing (root, apt), starts munged/slurmctld/slurmd for the test only and stops them by PID.
# Exit 77 (skipped) where that is impossible; `ctest -LE slurm` leaves it out.
add_test(NAME scripts_slurm
         COMMAND ${LOOPBENCH_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_sweep.py ${PROJECT_BINARY_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(scripts_slurm PROPERTIES ENVIRONMENT "CI=1;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1"
                     TIMEOUT 300 LABELS slurm SKIP_RETURN_CODE 77)
