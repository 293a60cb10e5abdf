/* Output files: written to a temporary file beside the target and renamed
 * into place, so a reader never sees half a result. */
#ifndef DVA_IO_H
#define DVA_IO_H

#include <stdio.h>

#include "dva/context.h"

typedef dva_status (*dva_writer)(FILE *out, void *arg, dva_ctx *ctx);

/* Run writer on "PATH.tmp.PID", flush, and rename it to path. On any
 * failure the temporary is removed and path is left as it was. */
dva_status dva_write_atomic(const char *path, dva_writer writer, void *arg,
                            dva_ctx *ctx);

/* mkdir -p; DVA_EIO with a message on failure. */
dva_status dva_mkdirs(const char *dir, dva_ctx *ctx);

#endif
