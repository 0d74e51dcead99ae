/* The public header compiles as strict C99 (-Wall -Wextra -Werror
 * -pedantic) and every function links against the shared library, which
 * checks that each WINNOW_API symbol is exported. Built, not run by a test;
 * run by hand it fails cleanly (nothing listens on the address). */
#include <stdio.h>

#include "winnow/client.h"

int main(void) {
  winnow_options options;
  winnow_client* client = NULL;
  double centres[3] = {0.0, 0.0, 0.0}, volumes[1] = {1.0};
  double u[3] = {0.0, 0.0, 0.0}, grad_u[9] = {0.0}, grad_p[3] = {0.0, 0.0, 0.0};
  double eps[1], source[3], beta[1], vbar[3];
  int rc;
  winnow_options_init(&options);
  options.timeout_seconds = 1.0;
  rc = winnow_connect("tcp://127.0.0.1:1", &options, &client);
  if (rc == WINNOW_OK) {
    rc = winnow_send_mesh(client, 0, 1, centres, volumes, 1e-3, 0.0, eps);
    if (rc == WINNOW_OK)
      rc = winnow_exchange(client, 1, 1.2, 1.8e-5, 1e-3, u, grad_u, grad_p, eps, source, beta, vbar);
    if (rc == WINNOW_OK) rc = winnow_request_output(client, 1);
    if (rc == WINNOW_OK) {
      double summary[WINNOW_DEM_SUMMARY_VALUES];
      if (winnow_dem_summary(client, summary) == WINNOW_OK) printf("%g particles\n", summary[WINNOW_SUMMARY_PARTICLES]);
    }
    printf("capabilities %u, server time %g\n", (unsigned)winnow_capabilities(client), winnow_server_time(client));
  }
  printf("%s: %s\n", winnow_status_name(rc), winnow_last_error(client));
  winnow_close(client);
  return rc == WINNOW_OK ? 0 : 1;
}
