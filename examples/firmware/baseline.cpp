// Size probe: controller_only.cpp without the controller (same startup, same volatile I/O). The
// difference between the two images is the controller's flash and RAM.
volatile float g_in[22];
volatile float g_out[4];
volatile int g_pair = 5;
volatile int g_steps = 1;

int main() {
  for (int k = 0; k < g_steps; ++k)
    for (int i = 0; i < 4; ++i) g_out[i] = g_in[i] + g_in[10 + i] + float(g_pair);
  return 0;
}
