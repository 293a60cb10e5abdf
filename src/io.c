#include "dva/io.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

dva_status dva_write_atomic(const char *path, dva_writer writer, void *arg,
                            dva_ctx *ctx)
{
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid())
        >= (int)sizeof tmp)
        return dva_fail(ctx, DVA_EIO, "%s: path too long", path);
    FILE *f = fopen(tmp, "w");
    if (!f)
        return dva_fail(ctx, DVA_EIO, "%s: cannot write (%s)", path,
                        strerror(errno));
    dva_status st = writer(f, arg, ctx);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        if (!st)
            st = dva_fail(ctx, DVA_EIO, "%s: write failed", path);
    }
    if (!st && rename(tmp, path) != 0)
        st = dva_fail(ctx, DVA_EIO, "%s: cannot rename into place (%s)", path,
                      strerror(errno));
    if (st)
        remove(tmp);
    return st;
}

dva_status dva_mkdirs(const char *dir, dva_ctx *ctx)
{
    char buf[4096];
    if (!dir[0] || snprintf(buf, sizeof buf, "%s", dir) >= (int)sizeof buf)
        return dva_fail(ctx, DVA_EIO, "\"%s\": not a usable directory name", dir);
    for (char *p = buf + 1; ; p++) {
        int end = *p == '\0';
        if (*p == '/' || end) {
            *p = '\0';
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return dva_fail(ctx, DVA_EIO, "%s: cannot create directory "
                                "(%s)", buf, strerror(errno));
            if (end)
                break;
            *p = '/';
        }
    }
    return DVA_OK;
}
