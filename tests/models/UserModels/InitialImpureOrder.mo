within UserModels;
model InitialImpureOrder "impure functions in initial equations: each evaluated once, in the order of the data"
  impure function start "stores seed in the generator's state; returns the id to pass on"
    input Integer seed;
    output Integer id;
  external "C" id = userImpureStart(seed)
    annotation(Include = "static int userImpureState = -1, userImpureCalls = 0;
static int userImpureStart(int seed) { userImpureState = seed; return ++userImpureCalls; }
static double userImpureDraw(int id) { return id == userImpureCalls && userImpureState >= 0 ? 2.0 * userImpureState : -1000.0; }");
  end start;
  impure function draw "2 seed, if start gave id and was called last; -1000 otherwise"
    input Integer id;
    output Real y;
  external "C" y = userImpureDraw(id)
    annotation(Include = "static int userImpureState = -1, userImpureCalls = 0;
static int userImpureStart(int seed) { userImpureState = seed; return ++userImpureCalls; }
static double userImpureDraw(int id) { return id == userImpureCalls && userImpureState >= 0 ? 2.0 * userImpureState : -1000.0; }");
  end draw;
  parameter Integer seed = 5;
  parameter Real v(fixed = false) "draw(id) = 10";
  parameter Integer id(fixed = false) "start(seed)";
  Real x(start = 0, fixed = true);
  Integer k(start = 0) "id, remembered at initialization: its change makes the initialization a second event pass";
initial equation
  v = draw(id);
  id = start(seed);
equation
  der(x) = v;
  when initial() then
    k = id;
  end when;
  annotation(experiment(StopTime = 1, Interval = 0.01));
end InitialImpureOrder;
