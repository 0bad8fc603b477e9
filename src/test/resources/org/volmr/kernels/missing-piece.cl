/* a kernel whose piece is missing: RaycastDefinesTest */
#include "raycast/no-such-piece.cl"
