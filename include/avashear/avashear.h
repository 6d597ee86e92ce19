/* avashear: the engine's public API in one include. */
#ifndef AVASHEAR_AVASHEAR_H
#define AVASHEAR_AVASHEAR_H

#define AVA_VERSION_MAJOR 0
#define AVA_VERSION_MINOR 1
#define AVA_VERSION_PATCH 0
#define AVA_VERSION "0.1.0"

#include "avashear/status.h"
#include "avashear/rheology.h"
#include "avashear/rke.h"
#include "avashear/profile.h"
#include "avashear/fit.h"
#include "avashear/column.h"
#include "avashear/batch.h"

/* Version of the linked library, e.g. "0.1.0". */
const char *ava_version(void);

#endif
