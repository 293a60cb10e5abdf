#include "dva/io.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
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

/* Split "a,b" into two strict numbers; -1 when the row is not that. */
static int psd_row(char *line, double *f, double *s)
{
    char *comma = strchr(line, ',');
    if (!comma || strchr(comma + 1, ','))
        return -1;
    *comma = '\0';
    char *a = line, *b = comma + 1, *e;
    while (*a == ' ' || *a == '\t')
        a++;
    while (*b == ' ' || *b == '\t')
        b++;
    for (e = b + strlen(b); e > b && strchr(" \t\r\n", e[-1]); e--)
        e[-1] = '\0';
    for (e = a + strlen(a); e > a && strchr(" \t", e[-1]); e--)
        e[-1] = '\0';
    return dva_parse_double(a, f) || dva_parse_double(b, s) ? -1 : 0;
}

static dva_status psd_check(const char *path, int line, double f, double s,
                            double prev_f, int n, int max, dva_ctx *ctx)
{
    if (n >= max)
        return dva_fail(ctx, DVA_EINPUT, "%s:%d: expected at most %d rows, "
                        "found more", path, line, max);
    if (!(f >= 0) || (n > 0 && !(f > prev_f)))
        return dva_fail(ctx, DVA_EINPUT, "%s:%d: frequency_hz: expected a "
                        "frequency >= 0 above the previous row's (%.10g), "
                        "found %.10g", path, line, prev_f, f);
    if (!(s >= 0))
        return dva_fail(ctx, DVA_EINPUT, "%s:%d: psd: expected a number >= 0, "
                        "found %.10g", path, line, s);
    return DVA_OK;
}

dva_status dva_read_psd_csv(const char *path, double *f_hz, double *psd,
                            int max, int *n, dva_ctx *ctx)
{
    FILE *fp = fopen(path, "r");
    if (!fp)
        return dva_fail(ctx, DVA_EINPUT, "%s: cannot read the PSD file (%s)",
                        path, strerror(errno));
    char buf[512];
    int line = 0, any = 0;
    dva_status st = DVA_OK;
    *n = 0;
    while (!st && fgets(buf, sizeof buf, fp)) {
        line++;
        char copy[512];
        double f, s;
        snprintf(copy, sizeof copy, "%s", buf);
        copy[strcspn(copy, "\r\n")] = '\0';
        if (copy[0] == '\0' || copy[0] == '#')
            continue;
        if (psd_row(buf, &f, &s) != 0) {
            if (line == 1 && strcmp(copy, "frequency_hz,psd") == 0)
                continue;
            st = dva_fail(ctx, DVA_EINPUT, "%s:%d: expected a row "
                          "\"frequency_hz,psd\" of two numbers, found \"%.60s\"",
                          path, line, copy);
            break;
        }
        st = psd_check(path, line, f, s, *n ? f_hz[*n - 1] : 0.0, *n, max, ctx);
        if (!st) {
            f_hz[*n] = f;
            psd[(*n)++] = s;
            any |= s > 0;
        }
    }
    if (!st && ferror(fp))
        st = dva_fail(ctx, DVA_EINPUT, "%s: read error", path);
    if (!st && (*n < 2 || !any))
        st = dva_fail(ctx, DVA_EINPUT, "%s: expected at least 2 rows with some "
                      "psd > 0, found %d row%s%s", path, *n, *n == 1 ? "" : "s",
                      *n >= 2 ? " all zero" : "");
    fclose(fp);
    return st;
}

const char *dva_format_double(char *buf, double v, int as_real)
{
    if (!isfinite(v)) {
        strcpy(buf, isnan(v) ? "nan" : v > 0 ? "inf" : "-inf");
        return buf;
    }
    /* the fewest digits that read back (more never stop reading back): a
     * normal value that 15 or fewer do reads back from its 15 (DBL_DIG: a
     * decimal of 15 digits survives the trip through a double), whose
     * zeros %g drops; else 16, else 17, which always do. A subnormal, with
     * fewer bits, counts up from 1. */
    for (int digits = v != 0 && fabs(v) < DBL_MIN ? 1 : 15; digits <= 17;
         digits++) {
        snprintf(buf, DVA_REAL_TEXT_MAX, "%.*g", digits, v);
        if (strtod(buf, NULL) == v)
            break;
    }
    /* at 15 digits and more %g writes 20000, not 2e+04, below 1e15 */
    if (as_real && !strpbrk(buf, ".e"))
        strcat(buf, ".0");
    return buf;
}

/* ---- the lock of an output directory ----------------------------------- */

dva_status dva_dir_lock(const char *dir, dva_dir_lock_t *lk, dva_ctx *ctx)
{
    lk->fd = -1;
    if (snprintf(lk->path, sizeof lk->path, "%s/.dva.lock", dir)
        >= (int)sizeof lk->path)
        return dva_fail(ctx, DVA_EIO, "%s: path too long", dir);
    /* the holder removes the file when done: a lock taken on a file that
     * was removed meanwhile is no lock, so take it again on the new one */
    for (int tries = 0; tries < 100; tries++) {
        int fd = open(lk->path, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
        if (fd < 0)
            return dva_fail(ctx, DVA_EIO, "%s: cannot create the lock file "
                            "(%s)", lk->path, strerror(errno));
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            char pid[32] = "";
            ssize_t n = read(fd, pid, sizeof pid - 1);
            pid[n > 0 ? n : 0] = '\0';
            pid[strcspn(pid, "\n")] = '\0';
            close(fd);
            return dva_fail(ctx, DVA_EINPUT, "%s: another dva run (pid %s) is "
                            "writing into this directory; wait for it to end "
                            "or choose another with -o", dir, pid[0] ? pid : "?");
        }
        struct stat held, now;
        if (fstat(fd, &held) == 0 && stat(lk->path, &now) == 0
            && held.st_ino == now.st_ino && held.st_dev == now.st_dev) {
            char pid[32];
            int len = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
            if (ftruncate(fd, 0) != 0 || write(fd, pid, (size_t)len) != len) {
                close(fd);
                return dva_fail(ctx, DVA_EIO, "%s: cannot write the lock file",
                                lk->path);
            }
            lk->fd = fd;
            return DVA_OK;
        }
        close(fd);
    }
    return dva_fail(ctx, DVA_EIO, "%s: cannot take the lock", lk->path);
}

void dva_dir_unlock(dva_dir_lock_t *lk)
{
    if (lk->fd < 0)
        return;
    unlink(lk->path); /* while still held: see dva_dir_lock */
    close(lk->fd);
    lk->fd = -1;
}

/* The PID of a "NAME.tmp.PID" file name, or 0. */
static long temp_pid(const char *name)
{
    const char *t = strstr(name, ".tmp.");
    while (t && strstr(t + 1, ".tmp."))
        t = strstr(t + 1, ".tmp.");
    if (!t || !t[5] || strspn(t + 5, "0123456789") != strlen(t + 5))
        return 0;
    return strtol(t + 5, NULL, 10);
}

int dva_remove_stale_temps(const char *dir)
{
    DIR *d = opendir(dir);
    if (!d)
        return 0;
    int removed = 0;
    long me = (long)getpid();
    for (struct dirent *e; (e = readdir(d));) {
        long pid = temp_pid(e->d_name);
        if (pid <= 0 || pid == me)
            continue;
        /* under the lock no other run writes here, live PID or not (a PID
         * may have been reused since the kill) */
        char path[4096];
        if (snprintf(path, sizeof path, "%s/%s", dir, e->d_name)
            < (int)sizeof path && remove(path) == 0)
            removed++;
    }
    closedir(d);
    return removed;
}

/* ---- manifests --------------------------------------------------------- */

static void manifest_path(char *out, size_t n, const char *dir,
                          const char *set)
{
    if (snprintf(out, n, "%s/%s.manifest", dir, set) >= (int)n)
        out[n - 1] = '\0';
}

/* Size and FNV-1a 64 of a file; -1 when it cannot be read. */
static int file_digest(const char *path, long *size, unsigned long long *h)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    unsigned char buf[16384];
    *h = 14695981039346656037ULL;
    *size = 0;
    for (size_t n; (n = fread(buf, 1, sizeof buf, f)) > 0; *size += (long)n)
        for (size_t i = 0; i < n; i++)
            *h = (*h ^ buf[i]) * 1099511628211ULL;
    int bad = ferror(f), err = errno;
    fclose(f);
    errno = bad ? err : 0;
    return bad ? -1 : 0;
}

dva_status dva_manifest_begin(const char *dir, const char *set, dva_ctx *ctx)
{
    char path[4096];
    manifest_path(path, sizeof path, dir, set);
    if (remove(path) != 0 && errno != ENOENT)
        return dva_fail(ctx, DVA_EIO, "%s: cannot remove (%s)", path,
                        strerror(errno));
    return DVA_OK;
}

typedef struct {
    const char *dir;
    const char *const *files;
    int n;
} manifest_job;

static dva_status write_manifest(FILE *f, void *arg, dva_ctx *ctx)
{
    const manifest_job *j = arg;
    fprintf(f, "# dva manifest: the files of one complete run, written after "
            "them; size and FNV-1a 64 of each\n");
    for (int i = 0; i < j->n; i++) {
        char path[4096];
        long size;
        unsigned long long h;
        snprintf(path, sizeof path, "%s/%s", j->dir, j->files[i]);
        if (file_digest(path, &size, &h) != 0)
            return dva_fail(ctx, DVA_EIO, "%s: cannot read back for the "
                            "manifest (%s)", path, strerror(errno));
        fprintf(f, "%s %ld %016llx\n", j->files[i], size, h);
    }
    return DVA_OK;
}

dva_status dva_manifest_commit(const char *dir, const char *set,
                               const char *const *files, int n, dva_ctx *ctx)
{
    char path[4096];
    manifest_job j = {dir, files, n};
    manifest_path(path, sizeof path, dir, set);
    return dva_write_atomic(path, write_manifest, &j, ctx);
}

dva_status dva_manifest_check(const char *dir, const char *set, dva_ctx *ctx)
{
    char path[4096], line[4200];
    manifest_path(path, sizeof path, dir, set);
    FILE *f = fopen(path, "r");
    if (!f)
        return dva_fail(ctx, DVA_EINPUT, "%s: no manifest: the %s files in %s "
                        "are not a complete run", path, set, dir);
    dva_status st = DVA_OK;
    while (!st && fgets(line, sizeof line, f)) {
        char name[4096];
        long size, got_size;
        unsigned long long h, got;
        if (line[0] == '#')
            continue;
        if (sscanf(line, "%4095s %ld %llx", name, &size, &h) != 3) {
            st = dva_fail(ctx, DVA_EINPUT, "%s: malformed line", path);
            break;
        }
        char file[8200];
        snprintf(file, sizeof file, "%s/%s", dir, name);
        if (file_digest(file, &got_size, &got) != 0 || got_size != size
            || got != h)
            st = dva_fail(ctx, DVA_EINPUT, "%s: differs from %s (written by "
                          "another run, or after it)", file, path);
    }
    fclose(f);
    return st;
}
