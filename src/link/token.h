/*
 * The shared secret of the coupling link (docs/protocol.md, "Token"), read
 * the same way by the C client library and the DEM server.
 */
#ifndef WINNOW_PROTOCOL_TOKEN_H
#define WINNOW_PROTOCOL_TOKEN_H

#include <stdint.h>

#include "link/wire.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Room a caller gives winnow_token_from_environment: the longest token plus
 * a line ending. */
#define WINNOW_TOKEN_BUFFER (WINNOW_WIRE_MAX_TOKEN + 2u)

/* $WINNOW_TOKEN, else the contents of the file named by $WINNOW_TOKEN_FILE
 * with one trailing line ending (LF or CRLF) dropped; empty variables count
 * as unset. Copies the token into buf (not NUL-terminated) and sets *length
 * (0 when neither is set). WINNOW_ERR_ARGUMENT, with err saying why, for an
 * unreadable file or a token above WINNOW_WIRE_MAX_TOKEN bytes. */
int winnow_token_from_environment(char buf[WINNOW_TOKEN_BUFFER], uint32_t* length, winnow_wire_error* err);

#ifdef __cplusplus
}
#endif

#endif /* WINNOW_PROTOCOL_TOKEN_H */
