# configs/<kind>/*.yaml compiled into a .cpp (from TEMPLATE, whose @RBSIM_CONFIG_ENTRIES@
# becomes {name, text} pairs), so a built-in architecture or technology file is found from
# any working directory. Used by models/config (arch and tech).
function(rbsim_embed_configs kind template out)
  file(GLOB yamls CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/${kind}/*.yaml)
  list(SORT yamls)
  set(RBSIM_CONFIG_ENTRIES "")
  foreach(yaml ${yamls})
    get_filename_component(name ${yaml} NAME_WE)
    file(READ ${yaml} text)
    string(APPEND RBSIM_CONFIG_ENTRIES "      {\"${name}\", R\"rbsim_config(${text})rbsim_config\"},\n")
  endforeach()
  configure_file(${template} ${out} @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${yamls})
endfunction()

# configs/tech/*.yaml as tech_configs.cpp (builtin_tech_configs(), config/tech_params.h).
function(rbsim_embed_tech_configs out)
  rbsim_embed_configs(tech ${PROJECT_SOURCE_DIR}/models/config/tech_configs.cpp.in ${out})
endfunction()

# Text files compiled into a .cpp: TEMPLATE configured to OUT with each @VAR@ the text of
# its FILE (VAR FILE pairs); a changed file reconfigures.
function(rbsim_embed_files template out)
  set(pairs ${ARGN})
  set(files "")
  while(pairs)
    list(POP_FRONT pairs var path)
    file(READ ${path} ${var})
    list(APPEND files ${path})
  endwhile()
  configure_file(${template} ${out} @ONLY)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${files})
endfunction()
