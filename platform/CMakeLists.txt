rov_glob_library(rov_platform DIRS linux LINK rov_hal Threads::Threads)
