/* a kernel that includes itself: RaycastDefinesTest */
#include "includes-itself.cl"
