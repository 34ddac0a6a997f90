/* fibrilnet: quasi-static tensile tests of cross-linked collagen fibril networks.
   Umbrella header; one header per module beside it in include/fibrilnet/. */
#pragma once
#include <petsc.h>
#include "fibrilnet/material.h"
#include "fibrilnet/network.h"
#include "fibrilnet/cells.h"
#include "fibrilnet/terms.h"
#include "fibrilnet/energy.h"
#include "fibrilnet/solver.h"
#include "fibrilnet/fracture.h"
#include "fibrilnet/observe.h"
#include "fibrilnet/stats.h"
#include "fibrilnet/cli.h"
#include "fibrilnet/util.h"
