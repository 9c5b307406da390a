within HexLow.Functions;
function prioritizedSpeedSq
  "Squared speed of rotor i under its limits with priorities: thrust, then roll/pitch, then yaw"
  input Real thrustShare "Every rotor's squared speed for the thrust alone, within [lower, upper]";
  input Real rp1 "Change of rotor 1's squared speed that the roll and pitch torques ask for";
  input Real rp2 "The same for rotor 2";
  input Real rp3 "The same for rotor 3";
  input Real rp4 "The same for rotor 4";
  input Real rp5 "The same for rotor 5";
  input Real rp6 "The same for rotor 6";
  input Real yaw1 "Change of rotor 1's squared speed that the yaw torque asks for";
  input Real yaw2 "The same for rotor 2";
  input Real yaw3 "The same for rotor 3";
  input Real yaw4 "The same for rotor 4";
  input Real yaw5 "The same for rotor 5";
  input Real yaw6 "The same for rotor 6";
  input Real lower "Smallest squared speed";
  input Real upper "Largest squared speed (> lower)";
  input Integer i "Rotor whose squared speed is returned, 1 to 6";
  output Real y "Squared speed of rotor i, within [lower, upper]";
protected
  Real rp[6] "Roll/pitch changes";
  Real yaw[6] "Yaw changes";
  Real aRollPitch "Share of the roll/pitch change that fits, in [0, 1]";
  Real aYaw "Share of the yaw change that fits in what is left, in [0, 1]";
  Real b "A rotor's squared speed with thrust and roll/pitch";
algorithm
  // scalars rather than vectors: the front end passes a vector of unknowns to a function it
  // compiles as its first element only (noted in docs/exporter.md)
  rp[1] := rp1; rp[2] := rp2; rp[3] := rp3; rp[4] := rp4; rp[5] := rp5; rp[6] := rp6;
  yaw[1] := yaw1; yaw[2] := yaw2; yaw[3] := yaw3; yaw[4] := yaw4; yaw[5] := yaw5; yaw[6] := yaw6;
  aRollPitch := 1;
  for j in 1:6 loop
    if rp[j] > 0 then
      aRollPitch := min(aRollPitch, (upper - thrustShare)/rp[j]);
    elseif rp[j] < 0 then
      aRollPitch := min(aRollPitch, (lower - thrustShare)/rp[j]);
    end if;
  end for;
  aRollPitch := max(aRollPitch, 0);
  aYaw := 1;
  for j in 1:6 loop
    b := thrustShare + aRollPitch*rp[j];
    if yaw[j] > 0 then
      aYaw := min(aYaw, (upper - b)/yaw[j]);
    elseif yaw[j] < 0 then
      aYaw := min(aYaw, (lower - b)/yaw[j]);
    end if;
  end for;
  aYaw := max(aYaw, 0);
  y := min(max(thrustShare + aRollPitch*rp[i] + aYaw*yaw[i], lower), upper);
  annotation(Icon(coordinateSystem(preserveAspectRatio=false, extent={{-100,-100},{100,100}}), graphics={
      Text(extent={{-150,105},{150,145}}, textString="%name", textColor={0,0,255}),
      Ellipse(extent={{-100,-100},{100,100}}, lineColor={108,88,49}, fillColor={255,215,136},
        fillPattern=FillPattern.Solid),
      Text(extent={{-90,-90},{90,90}}, textString="f", textColor={108,88,49})}),
    Documentation(info="<html><p>The thrust's share comes first (the caller limits it to
[lower, upper]); of the roll/pitch change the largest share a in [0, 1] that keeps every rotor in
range is added, so the torque keeps its direction and loses size; of the yaw change the largest
share that fits in what is then left. The final clip only removes rounding. A loop, so it is
compiled to a C function, not inlined into the equations: its branches are no events, and the
result is continuous in the inputs (each share is continuous where a change crosses zero).</p></html>"));
end prioritizedSpeedSq;
