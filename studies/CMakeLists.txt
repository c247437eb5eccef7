# The paper's studies (film, stiffness and vibration studies of its figures), apart from the
# tool's core: each writes CSV, SVG and a Markdown page of its conditions and findings. Above
# workflows/ (run configs) and reports/ (gnuplot).
add_library(bearingcal_studies studies.cc vibration_studies.cc)
add_library(bearingcal::studies ALIAS bearingcal_studies)
target_include_directories(bearingcal_studies PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(bearingcal_studies PUBLIC bearingcal::workflows bearingcal::reports)
