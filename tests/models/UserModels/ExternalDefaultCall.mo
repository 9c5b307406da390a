within UserModels;
model ExternalDefaultCall "External C functions without an explicit call: each array is passed with its sizes"
  function weightedSum "sum of w[i] * u[i], in C, called the default way (MLS 12.9.1.1)"
    input Real w[:];
    input Real u[size(w, 1)];
    output Real y;
  external "C"
    annotation(Include = "#include <stddef.h>
static double weightedSum(const double *w, size_t nw, const double *u, size_t nu) {
  double s = 0.0; size_t i;
  for (i = 0; i < nw && i < nu; i++) s += w[i] * u[i];
  return nw == nu ? s : -1.0e9;
}");
  end weightedSum;
  function scaled "y = k * u, an array output passed after the input with its size"
    input Real k;
    input Real u[:];
    output Real y[size(u, 1)];
  external "C"
    annotation(Include = "#include <stddef.h>
static void scaled(double k, const double *u, size_t nu, double *y, size_t ny) {
  size_t i;
  for (i = 0; i < nu && i < ny; i++) y[i] = k * u[i];
}");
  end scaled;
  output Real s = weightedSum({1, 2, 3}, {time, 2 * time, 3 * time}) "14 t";
  output Real z[2] = scaled(3, {time, 1}) "{3 t, 3}";
  annotation(experiment(StopTime = 1, Interval = 0.01));
end ExternalDefaultCall;
