within ExporterTests;
package Functions "User functions with algorithm sections"
end Functions;
