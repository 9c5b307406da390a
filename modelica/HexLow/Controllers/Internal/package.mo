within HexLow.Controllers;
package Internal "Building blocks of the controllers"
  annotation(Documentation(info="<html><p>Not meant to be used on their own.</p></html>"));
end Internal;
