/* The network: nodes, fibrils (chains of segments), cross-links, grips.
   Units: µm for lengths everywhere (doc/model.md). */
#pragma once
#include <petsc.h>
#include "fibrilnet/material.h"

/* Grip membership of a node. */
typedef enum { FN_GRIP_FREE = 0, FN_GRIP_FIXED = 1, FN_GRIP_MOVING = 2 } FNGrip;

/* A cross-link: four springs between the neighbours of two centre nodes
   (doc/model.md, energy term 4). */
#define FN_LINK_SPRINGS 4

typedef struct {
  MPI_Comm   comm;     /* the ranks that solve it together, each holding it whole (PETSC_COMM_SELF unless FNNetworkFromOptions() was given another) */
  FNMaterial material; /* read from options by FNNetworkCreate */
  PetscReal  box[3];   /* Lx, Ly, Lz; loading along y */
  PetscInt   n_nodes;
  PetscReal *x;      /* 3 per node: current positions */
  PetscInt  *fibril; /* fibril index of each node */
  PetscInt  *grip;   /* FNGrip of each node */
  PetscInt   n_fibrils;

  PetscInt   n_segments;
  PetscInt  *segment;      /* 2 per segment: its node indices */
  PetscReal *segment_rest; /* rest length per segment */

  PetscInt   n_links;
  PetscInt  *link_centre; /* 2 per link: centre nodes i (fibril A), j (fibril B) */
  PetscInt  *link_spring; /* 2*FN_LINK_SPRINGS per link: node pairs of its springs */
  PetscReal *link_rest;   /* FN_LINK_SPRINGS per link: rest lengths */

  /* Derived from the segments by FNNetworkFinalize(): one bending term per node
     joined to exactly two segments of its fibril. */
  PetscInt  n_bends;
  PetscInt *bend; /* 3 per bend: previous, middle, next node */

  /* Fracture (solve/fracture.c) marks elements broken; the energy terms skip
     them. All false after allocation. */
  PetscBool *segment_broken, *link_broken, *bend_broken;
} FNNetwork_s;
typedef FNNetwork_s *FNNetwork;

PetscErrorCode FNNetworkCreate(FNNetwork *net);
/* Each allocates one part of the network, zeroed, and sets its count. */
PetscErrorCode FNNetworkAllocateNodes(FNNetwork net, PetscInt n_nodes);
PetscErrorCode FNNetworkAllocateSegments(FNNetwork net, PetscInt n_segments);
PetscErrorCode FNNetworkAllocateLinks(FNNetwork net, PetscInt n_links);
PetscErrorCode FNNetworkFinalize(FNNetwork net);
PetscErrorCode FNNetworkDestroy(FNNetwork *net);

/* Grip geometry derived from grip membership: the gauge length L0 is the gap
   between the highest fixed-grip node and the lowest moving-grip node. */
PetscErrorCode FNNetworkGaugeLength(FNNetwork net, PetscReal *L0);
/* The highest fixed-grip node's y and the lowest moving-grip node's in
   net->x (PETSC_MIN_REAL, PETSC_MAX_REAL for an empty grip). */
void FNNetworkGripEdges(FNNetwork net, PetscReal *top_of_fixed, PetscReal *bottom_of_moving);
/* Fraction of nodes in the connected cluster (segments and link springs) that
   joins the fixed grip to the moving grip; 0 when none does. */
PetscErrorCode FNNetworkSpanningFraction(FNNetwork net, PetscReal *fraction);
/* The connected clusters (through intact segments and link springs) that
   the nodes marked in member[] form among themselves. */
PetscErrorCode FNNetworkCountClusters(FNNetwork net, const PetscBool member[], PetscInt *clusters);
/* Separation d = x_q - x_p and its length; errors out on coincident nodes,
   whose direction (and so force) is undefined. */
PetscErrorCode FNSeparation(const PetscReal *x, PetscInt p, PetscInt q, PetscReal d[3], PetscReal *r);
/* A 64-bit hash of the network as built (counts, positions, grips,
   topology, rest lengths; not what broke): a checkpoint is resumed only
   into the network it was written for. */
PetscErrorCode FNNetworkFingerprint(FNNetwork net, uint64_t *fingerprint);
/* Prints counts, volume fraction, density profiles and spanning fraction. */
PetscErrorCode FNNetworkReport(FNNetwork net, PetscViewer viewer);

/* Generation from options (-fibrils, -box, -link_dist, -link_prob, -seed, ...). */
#define FN_DEFAULT_LINK_PROBABILITY 0.5
PetscErrorCode FNNetworkGenerate(MPI_Comm comm, FNNetwork *net);

/* The network file (doc/files.md documents the format). */
PetscErrorCode FNNetworkWrite(FNNetwork net, const char path[]);
PetscErrorCode FNNetworkRead(MPI_Comm comm, const char path[], FNNetwork *net);
/* -net FILE if given, otherwise a generated network. */
PetscErrorCode FNNetworkFromOptions(MPI_Comm comm, FNNetwork *net);

/* LAMMPS data file and input scripts for the same model. */
PetscErrorCode FNNetworkExportLammps(FNNetwork net, const char dir[]);
