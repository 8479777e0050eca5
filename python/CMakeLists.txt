# The Python module `wetdem` (docs/python.md), built into the build tree's python/ folder
# (PYTHONPATH=build/<preset>/python) and installed into <prefix>/lib/python3.X/dist-packages
# next to <prefix>/bin/wetdem. A top layer over wetdem_core: nothing in src/ includes it.
#   wetdem/__init__.py, wetdem/_readers.py   pure Python (read_run, read_sweep): no build needed
#   bindings/module.cpp                      the compiled part, wetdem._wetdem (Simulation)
set(_pkg_dir ${CMAKE_CURRENT_BINARY_DIR}/wetdem)

# NO_EXTRAS: no link-time optimisation (the core library is not LTO-compiled) and no strip
pybind11_add_module(_wetdem MODULE NO_EXTRAS bindings/module.cpp)
target_link_libraries(_wetdem PRIVATE wetdem_core wetdem_warnings)
# export only PyInit__wetdem, not the symbols of the static core library
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang" AND NOT APPLE)
  target_link_options(_wetdem PRIVATE "LINKER:--exclude-libs,ALL")
endif()
set_target_properties(_wetdem PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_pkg_dir})

# the pure-Python files and the compiled part's type stubs (_wetdem.pyi), copied
# (configure_file re-runs CMake when one of them changes)
file(GLOB _py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wetdem/*.py ${CMAKE_CURRENT_SOURCE_DIR}/wetdem/*.pyi)
foreach(f ${_py_files})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${_pkg_dir}/${n} COPYONLY)
endforeach()

set(WETDEM_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the wetdem Python package (relative to the prefix)")
install(TARGETS _wetdem LIBRARY DESTINATION ${WETDEM_PYTHON_INSTALL_DIR}/wetdem)
install(FILES ${_py_files} DESTINATION ${WETDEM_PYTHON_INSTALL_DIR}/wetdem)

# wetdem_plot (the plot style and the paper's figures, pure Python) next to the module, so
# that `from wetdem_plot import style` works wherever `import wetdem` does (the notebook,
# a user's script with PYTHONPATH=build/<preset>/python or the installed prefix)
file(GLOB _plot_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/wetdem_plot/*.py)
foreach(f ${_plot_files})
  get_filename_component(n ${f} NAME)
  configure_file(${f} ${CMAKE_CURRENT_BINARY_DIR}/wetdem_plot/${n} COPYONLY)
endforeach()
install(FILES ${_plot_files} DESTINATION ${WETDEM_PYTHON_INSTALL_DIR}/wetdem_plot)
