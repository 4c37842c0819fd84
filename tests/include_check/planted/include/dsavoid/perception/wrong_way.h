// Planted: a public header may not include PCL.
#include <pcl/point_types.h>
