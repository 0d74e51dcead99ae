#include "link/token.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int token_error(winnow_wire_error* err, const char* format, ...) {
  va_list args;
  va_start(args, format);
  if (err) vsnprintf(err->text, sizeof err->text, format, args);
  va_end(args);
  return WINNOW_ERR_ARGUMENT;
}

static int read_token_file(const char* path, char* buf, uint32_t* length, winnow_wire_error* err) {
  size_t n;
  FILE* f = fopen(path, "rb");
  if (!f)
    return token_error(err, "cannot read the token file \"%s\" named by WINNOW_TOKEN_FILE: %s", path, strerror(errno));
  n = fread(buf, 1, WINNOW_TOKEN_BUFFER, f);
  if (ferror(f)) {
    fclose(f);
    return token_error(err, "cannot read the token file \"%s\" named by WINNOW_TOKEN_FILE", path);
  }
  fclose(f);
  if (n > 0 && buf[n - 1] == '\n') --n;
  if (n > 0 && buf[n - 1] == '\r') --n;
  if (n > WINNOW_WIRE_MAX_TOKEN)
    return token_error(err, "the token file \"%s\" holds more than %u bytes, the protocol's maximum", path,
                       WINNOW_WIRE_MAX_TOKEN);
  *length = (uint32_t)n;
  return WINNOW_OK;
}

int winnow_token_from_environment(char buf[WINNOW_TOKEN_BUFFER], uint32_t* length, winnow_wire_error* err) {
  const char* env = getenv("WINNOW_TOKEN");
  const char* file = getenv("WINNOW_TOKEN_FILE");
  *length = 0;
  if (env && *env) {
    const size_t n = strlen(env);
    if (n > WINNOW_WIRE_MAX_TOKEN)
      return token_error(err, "WINNOW_TOKEN is %zu bytes; the protocol allows %u", n, WINNOW_WIRE_MAX_TOKEN);
    memcpy(buf, env, n);
    *length = (uint32_t)n;
    return WINNOW_OK;
  }
  if (file && *file) return read_token_file(file, buf, length, err);
  return WINNOW_OK;
}
