add_executable(dragonfire_cli main.cpp)
set_target_properties(dragonfire_cli PROPERTIES OUTPUT_NAME dragonfire)
target_link_libraries(dragonfire_cli PRIVATE dragonfire CLI11::CLI11)
install(TARGETS dragonfire_cli RUNTIME DESTINATION bin)
