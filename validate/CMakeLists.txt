# Installs the validation layer (Python, no build step) with the programs:
# cmake --install build --prefix P puts the package in
# P/lib/sphsw/python/sphsw_validate (with the commit and build type it was built
# from, _build_info.py) and the command P/bin/sphsw-validate, which runs it
# with P's sphsw, sphsw-spectral, catalog and references, from any folder.
# (validate/pyproject.toml installs the same package with pip instead.)
include(GNUInstallDirs)
set(SPHSW_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/sphsw/python)
# The subpackages come with it (install(DIRECTORY) keeps the folders), and
# the report templates (report/templates/*.j2 and the stylesheets they include).
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/sphsw_validate/ DESTINATION ${SPHSW_PYTHON_DIR}/sphsw_validate
        FILES_MATCHING PATTERN "*.py" PATTERN "*.toml" PATTERN "*.j2" PATTERN "*.css"
        PATTERN "__pycache__" EXCLUDE)
install(FILES ${SPHSW_GENERATED}/validate_build_info.py DESTINATION ${SPHSW_PYTHON_DIR}/sphsw_validate
        RENAME _build_info.py)
configure_file(sphsw-validate.in ${CMAKE_CURRENT_BINARY_DIR}/sphsw-validate @ONLY)
install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/sphsw-validate DESTINATION ${CMAKE_INSTALL_BINDIR})
