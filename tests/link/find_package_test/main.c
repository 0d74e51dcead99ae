/* Links the installed library and calls into it without a server. */
#include <stdio.h>
#include <string.h>

#include <winnow/client.h>

int main(void) {
  winnow_options options;
  winnow_client* client = NULL;
  int rc;
  winnow_options_init(&options);
  /* A bad address fails locally, before any network use. */
  rc = winnow_connect("nonsense", &options, &client);
  printf("%s: %s\n", winnow_status_name(rc), winnow_last_error(client));
  winnow_close(client);
  return rc == WINNOW_ERR_ARGUMENT && strcmp(winnow_status_name(WINNOW_ERR_AUTH), "WINNOW_ERR_AUTH") == 0 ? 0 : 1;
}
