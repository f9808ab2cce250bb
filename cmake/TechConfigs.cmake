# configs/tech/*.yaml compiled into OUT (a .cpp defining builtin_tech_configs()), so
# `arch.tech: NAME` works from any working directory: used by models/tlm and by the arch
# fuzz target (which compiles the arch and tech parsers without SystemC).
function(rbsim_embed_tech_configs out)
  file(GLOB yamls CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/tech/*.yaml)
  list(SORT yamls)
  set(RBSIM_TECH_ENTRIES "")
  foreach(yaml ${yamls})
    get_filename_component(tech_name ${yaml} NAME_WE)
    file(READ ${yaml} tech_text)
    string(APPEND RBSIM_TECH_ENTRIES "      {\"${tech_name}\", R\"rbsim_tech(${tech_text})rbsim_tech\"},\n")
  endforeach()
  configure_file(${PROJECT_SOURCE_DIR}/models/tlm/tech_configs.cpp.in ${out} @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${yamls})
endfunction()
