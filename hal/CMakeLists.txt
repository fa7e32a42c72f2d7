rov_glob_library(rov_hal DIRS .)
