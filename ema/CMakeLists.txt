artimate_add_library(ema
  SOURCES
    recording.cpp
    read.cpp
    write.cpp
    orientation.cpp
    pos_ag500.cpp
    pos_ag501.cpp
    est_track.cpp
    ndi_tsv.cpp
    table.cpp
    mview.cpp
    track_layout.cpp
    channel_map.cpp
    head_correct.cpp
    repair.cpp
    filter.cpp
    preprocess.cpp
    trajectories.cpp
    segmentation.cpp
    segmentation_lab.cpp
    segmentation_textgrid.cpp
    segmentation_trans.cpp
  DEPS artimate::core)

# MVIEW .mat sessions need libmatio (Debian: libmatio-dev); without it the reader says so.
pkg_check_modules(MATIO IMPORTED_TARGET GLOBAL matio)
if(MATIO_FOUND)
  # Only mview.cpp sees matio: the other sources keep their flags (and ccache entries).
  target_link_libraries(artimate_ema PRIVATE $<LINK_ONLY:PkgConfig::MATIO>)
  set_source_files_properties(mview.cpp PROPERTIES COMPILE_DEFINITIONS ARTIMATE_HAVE_MATIO
                              INCLUDE_DIRECTORIES "${MATIO_INCLUDE_DIRS}")
else()
  message(STATUS "libmatio not found: MVIEW .mat files will be refused (Debian: libmatio-dev)")
endif()
